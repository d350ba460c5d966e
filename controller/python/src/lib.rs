//! Python bindings of the PTPPC/TD controller: the extension module `space_arm_controller._native`.
//!
//! One class, `Ptppc`, wraps a [`DynLaw`] (the PTPPC, or the traditional PPC when a scenario says
//! `law = "traditional_ppc"`). It is built from a scenario file or TOML text ([`dynamic::from_toml`],
//! 6 joints) or from keyword parameters ([`dynamic::ptppc_from_spec`], 1 to [`MAX_JOINTS`] joints),
//! and every refusal carries the Rust error's message unchanged, so Python callers see exactly what
//! the `controller` command prints after `error: `.
//!
//! The step path copies the joint angles into a stack buffer, steps the law and either returns a
//! new NumPy array (`step`) or writes into the caller's (`step_into`). Status words become the
//! package's `Status` (an `enum.IntFlag`, defined in Python); the last one is cached per instance, so
//! a run of steps with the same status costs no Python-level enum construction.
//!
//! The GIL is kept during a step: a step takes well under a microsecond, less than releasing and
//! re-acquiring the GIL would.

use controller::TdGains;
use controller::config::read_scenario_text;
use controller::dynamic::{self, CallError, DynLaw, MAX_JOINTS, PtppcSpec};
use controller::params::MAX_TD_SUBSTEPS;
use controller::validation::ConfigError;
use ipc_types::status;
use numpy::{
    BorrowError, PyArray1, PyArrayDescr, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
    npyffi,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyComplex, PyDict, PyFloat, PyMapping, PyType};
use std::ffi::c_int;
use std::path::PathBuf;

pyo3::create_exception!(
    space_arm_controller._native,
    ControllerError,
    PyValueError,
    "A configuration, a first sample or an argument the controller refuses; the message is the Rust \
     controller's own (for a configuration: what the `controller` command prints after `error: `)."
);

/// The status bits of the wire contract ([`ipc_types::status`]), by their contract names: the
/// Python `Status` flag is checked against this table by the package's tests.
const STATUS_BITS: [(&str, u32); 11] = [
    ("CLAMP_Q_JOINT0", status::CLAMP_Q_JOINT0),
    ("CLAMP_X_JOINT0", status::CLAMP_X_JOINT0),
    ("CLAMP_Q_MASK", status::CLAMP_Q_MASK),
    ("CLAMP_X_MASK", status::CLAMP_X_MASK),
    ("REJECTED_NON_FINITE", status::REJECTED_NON_FINITE),
    ("REJECTED_OUT_OF_ORDER", status::REJECTED_OUT_OF_ORDER),
    ("TORQUE_SATURATED", status::TORQUE_SATURATED),
    ("NOT_STARTED", status::NOT_STARTED),
    ("TD_SATURATED", status::TD_SATURATED),
    ("DEADLINE_MISSED", status::DEADLINE_MISSED),
    ("REJECTED_MASK", status::REJECTED_MASK),
];

/// The package's `Status` class, imported once.
static STATUS_CLASS: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `numpy.generic`, the base class of NumPy's scalars, imported once.
static NUMPY_GENERIC: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// A value reachable only through `&mut`, so sharing a `&Exclusive<T>` between threads shares
/// nothing: `Sync` for any `Send` value (the pattern of the unstable `std::sync::Exclusive`).
///
/// Why: a `#[pyclass]` must be `Sync`, and [`DynLaw`] trait objects are `Send` only. PyO3's own
/// borrow flag already makes every `&mut self` method exclusive, so a mutex would add a lock to each
/// step for nothing.
struct Exclusive<T>(T);

// SAFETY: `Sync` allows `&Exclusive<T>` on several threads at once. Through a shared reference
// nothing of `T` is reachable (the only accessor, `get_mut`, needs `&mut self`), so no data race
// on `T` can arise from sharing; moving the value between threads is covered by `T: Send`.
unsafe impl<T: Send> Sync for Exclusive<T> {}

impl<T> Exclusive<T> {
    fn get_mut(&mut self) -> &mut T {
        &mut self.0
    }
}

/// A control law of run-time joint count: the paper's PTPPC, or the traditional PPC when a
/// scenario selects it.
///
/// Build it with `Ptppc.from_scenario(path)`, `Ptppc.from_toml(text)` or the keyword constructor
/// `Ptppc(*, joints=6, delta, gamma, xi, settling_time_s, k, torque_limit_nm, funnel_q_initial,
/// funnel_q_steady, funnel_x_initial, funnel_x_steady, reference_q_rad, td_gains=None,
/// td_substeps=1)` (a PTPPC of 1 to 8 joints regulating to the set point `reference_q_rad`;
/// per-joint values take a sequence or 1-D array of `joints` numbers, or one number for all
/// joints; `td_gains` is None for the paper's or a mapping with keys p0, p1, p2, s1, s2).
///
/// Call `start(t0, q0)` with the first sample, then `step(t, q)` (or `step_into(t, q, tau_out)`)
/// once per sample. A refused configuration, first sample or argument raises `ControllerError` (a
/// `ValueError`) with the Rust controller's message. A non-finite or out-of-order sample is not
/// an exception: it yields the safe output (zero torque) and a `Status` rejection bit, as in Rust.
#[pyclass(name = "Ptppc", module = "space_arm_controller._native")]
pub struct Ptppc {
    /// The wrapped law.
    law: Exclusive<Box<dyn DynLaw>>,
    /// Its joint count, kept outside `law` so `&self` getters need no exclusive borrow.
    joints: usize,
    /// Its name, ditto.
    law_name: &'static str,
    /// The last status word returned and its `Status` object.
    last_status: Option<(u32, Py<PyAny>)>,
}

impl Ptppc {
    fn wrap(law: Box<dyn DynLaw>) -> Self {
        Self { joints: law.joints(), law_name: law.name(), law: Exclusive(law), last_status: None }
    }

    /// `Status(bits)`, reusing the previous object when the bits repeat (the usual case).
    fn status_object(&mut self, py: Python<'_>, bits: u32) -> PyResult<Py<PyAny>> {
        if let Some((cached, object)) = &self.last_status
            && *cached == bits
        {
            return Ok(object.clone_ref(py));
        }
        let class = STATUS_CLASS.import(py, "space_arm_controller._status", "Status")?;
        let object = class.call1((bits,))?.unbind();
        self.last_status = Some((bits, object.clone_ref(py)));
        Ok(object)
    }
}

/// A configuration error as a Python exception, with the Rust message unchanged.
fn config_error(e: ConfigError) -> PyErr {
    ControllerError::new_err(e.to_string())
}

/// A refused call as a Python exception, with the Rust message unchanged.
fn call_error(e: CallError) -> PyErr {
    ControllerError::new_err(e.to_string())
}

/// A NumPy shape as Python prints it: `(2, 3)`, `(4,)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// Refuses a NumPy array that is neither one-dimensional nor (when `allow_scalar`) zero-dimensional.
fn refuse_multidimensional(value: &Bound<'_, PyAny>, what: &str, allow_scalar: bool) -> PyResult<()> {
    if let Ok(array) = value.cast::<PyUntypedArray>() {
        let ndim = array.ndim();
        if ndim != 1 && !(allow_scalar && ndim == 0) {
            return Err(ControllerError::new_err(format!(
                "{what} must be one-dimensional; got an array of shape {}",
                shape_text(array.shape())
            )));
        }
    }
    Ok(())
}

// Unchecked array access. The step path reads `q` and writes `tau_out` through the arrays' memory
// without rust-numpy's borrow registry (`readonly()`/`readwrite()`), which takes a mutex, inserts
// into a hash map and allocates on every borrow: about a fifth of the instructions of a
// `step_into` call (two borrows), and allocations the controller's step path otherwise never
// makes. What makes that sound:
//
// - the data is aligned (checked; an unaligned array takes the checked path) and its shape and
//   strides are the array's own, so the view covers exactly its `len` f64 values;
// - nothing else touches the memory while the view lives (a few loads or stores): this thread holds
//   the GIL (the module declares `gil_used = true`, so even a free-threaded interpreter runs with
//   the GIL once it is loaded), no Python code runs while the view lives, and a rust-numpy borrow
//   that could write cannot be alive on another thread (`PyReadwriteArray` is tied to its thread's
//   `Python<'py>` token and cannot cross `Python::detach`).
//
// What the registry would add is refusing an array that Rust code further up this same thread's
// stack holds through a `PyReadwriteArray` while it calls back into Python; this module never does,
// and a caller who builds that (Rust holding a mutable NumPy borrow across a Python callback that
// steps the law on the same array) is outside what these bindings support. Native code writing the
// array with the GIL released (NumPy on another thread) races with every reader, checked or not.

/// The array's NumPy flags (`NPY_ARRAY_*`).
fn array_flags(array: &Bound<'_, PyArray1<f64>>) -> c_int {
    // SAFETY: `array` is a live ndarray (type-checked by the cast that produced it) and this thread
    // is attached to the interpreter, which is all `_PyArray_GET_ITEM_DATA` needs.
    unsafe { (*npyffi::_PyArray_GET_ITEM_DATA(array.as_array_ptr())).flags }
}

/// Copies a one-dimensional float64 array of `buf.len()` values into `buf`.
fn copy_from_array(array: &Bound<'_, PyArray1<f64>>, what: &str, buf: &mut [f64]) -> PyResult<()> {
    if array_flags(array) & npyffi::NPY_ARRAY_ALIGNED != 0 {
        // SAFETY: aligned (checked just above); no writer while the view lives: see "Unchecked
        // array access" above.
        let view = unsafe { array.as_array() };
        for (slot, value) in buf.iter_mut().zip(view.iter()) {
            *slot = *value;
        }
    } else {
        let view = array.try_readonly().map_err(|e| ControllerError::new_err(format!("{what}: {e}")))?;
        for (slot, value) in buf.iter_mut().zip(view.as_array().iter()) {
            *slot = *value;
        }
    }
    Ok(())
}

/// Copies the joint angles `q` (a NumPy array of any dtype, or any sequence of numbers) into
/// `buf[..joints]`; a length other than `joints` is refused with [`CallError::WrongLength`]'s message.
///
/// A one-dimensional float64 array, the common case, is read through its memory without any Python
/// call; anything else element by element.
fn read_angles(q: &Bound<'_, PyAny>, what: &'static str, joints: usize, buf: &mut [f64; MAX_JOINTS]) -> PyResult<()> {
    let wrong_length = |given| call_error(CallError::WrongLength { what, given, joints });
    if let Ok(array) = q.cast::<PyArray1<f64>>() {
        if array.len() != joints {
            return Err(wrong_length(array.len()));
        }
        return copy_from_array(array, what, &mut buf[..joints]);
    }
    refuse_multidimensional(q, what, false)?;
    refuse_unreal_dtype(q, what)?;
    let given = q.len()?;
    if given != joints {
        return Err(wrong_length(given));
    }
    let mut count = 0;
    for item in q.try_iter()? {
        if count == joints {
            return Err(wrong_length(count + 1));
        }
        buf[count] = real_number(&item?, &format!("{what}[{count}]"))?;
        count += 1;
    }
    if count != joints {
        return Err(wrong_length(count));
    }
    Ok(())
}

/// What a real-valued argument takes, for the messages.
const REAL: &str = "a real number (float or int)";

/// The NumPy kind (`b'f'` floating, `b'i'`/`b'u'` integer, `b'b'` bool, `b'c'` complex, `b'O'`
/// object, …) of a NumPy array or scalar; `None` for anything else.
fn numpy_kind(value: &Bound<'_, PyAny>) -> PyResult<Option<u8>> {
    if let Ok(array) = value.cast::<PyUntypedArray>() {
        return Ok(Some(array.dtype().kind()));
    }
    let generic = NUMPY_GENERIC.import(value.py(), "numpy", "generic")?;
    if value.is_instance(generic)? {
        let dtype = value.getattr("dtype")?;
        return Ok(dtype.cast::<PyArrayDescr>().ok().map(|d| d.kind()));
    }
    Ok(None)
}

/// Whether a NumPy kind holds real numbers (an object array's items are checked one by one).
fn real_kind(kind: u8) -> bool {
    matches!(kind, b'f' | b'i' | b'u' | b'O')
}

/// Refuses a NumPy array whose dtype is not real numbers (complex, bool, strings, dates): NumPy
/// would convert each item to a float anyway, dropping an imaginary part with only a warning.
fn refuse_unreal_dtype(value: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    if let Ok(array) = value.cast::<PyUntypedArray>() {
        let kind = array.dtype().kind();
        if !real_kind(kind) {
            return Err(PyTypeError::new_err(format!(
                "{what} must hold real numbers (float or int); got {}",
                describe_array(value)
            )));
        }
    }
    Ok(())
}

/// A real number (`float`, `int`, a NumPy floating or integer scalar, anything else with
/// `__float__`), or a `TypeError` naming the argument. A complex number or a bool is refused:
/// Python and NumPy would take `True` as 1.0 and drop an imaginary part with only a warning.
fn real_number(value: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    // float and its subclasses (numpy.float64): the step path's case, with no further check.
    if let Ok(float) = value.cast::<PyFloat>() {
        return Ok(float.value());
    }
    let refused = |kind: &str| PyTypeError::new_err(format!("{what} must be {REAL}, not {kind}"));
    if value.is_instance_of::<PyBool>() {
        return Err(refused("bool"));
    }
    // complex and its subclass numpy.complex128.
    if value.is_instance_of::<PyComplex>() {
        return Err(refused(&type_name(value)));
    }
    if let Some(kind) = numpy_kind(value)?
        && !real_kind(kind)
    {
        return Err(refused(&match value.cast::<PyUntypedArray>() {
            Ok(_) => describe_array(value),
            Err(_) => type_name(value),
        }));
    }
    value.extract::<f64>().map_err(|e| PyTypeError::new_err(format!("{what}: {e}")))
}

/// An integer argument (`int`, a NumPy integer, anything with `__index__`), never a bool (an
/// `int` subclass that Python would take as 0 or 1); `allowed` says what it takes.
fn integer(value: &Bound<'_, PyAny>, what: &str, allowed: &str) -> PyResult<i64> {
    if value.is_instance_of::<PyBool>() || numpy_kind(value)? == Some(b'b') {
        return Err(PyTypeError::new_err(format!("{what} must be {allowed}, not bool")));
    }
    value
        .extract::<i64>()
        .map_err(|e| PyTypeError::new_err(format!("{what} must be {allowed}: {}", e.value(value.py()))))
}

/// The type of `value` as Python prints it, module included for other than builtins
/// (`complex`, `numpy.complex64`).
fn type_name(value: &Bound<'_, PyAny>) -> String {
    value.get_type().fully_qualified_name().map(|n| n.to_string()).unwrap_or_else(|_| "another type".into())
}

/// A per-joint keyword value: a number (the same for every joint) or a sequence / one-dimensional
/// array (one value per joint; the length is checked by [`dynamic::ptppc_from_spec`]).
fn per_joint(value: &Bound<'_, PyAny>, name: &str, joints: usize) -> PyResult<Vec<f64>> {
    refuse_multidimensional(value, name, true)?;
    refuse_unreal_dtype(value, name)?;
    match value.try_iter() {
        // Not iterable: a number for every joint (a 0-d array lands here too).
        Err(_) => Ok(vec![real_number(value, name)?; joints]),
        Ok(items) => items.enumerate().map(|(i, item)| real_number(&item?, &format!("{name}[{i}]"))).collect(),
    }
}

/// The keys of a `td_gains` mapping.
const TD_GAIN_KEYS: [&str; 5] = ["p0", "p1", "p2", "s1", "s2"];

/// `td_gains`: `None` for the paper's ([`TdGains::PAPER`]), or a mapping with exactly the keys
/// `p0`, `p1`, `p2`, `s1`, `s2` (their ranges are checked by the law's validation).
fn td_gains(value: Option<&Bound<'_, PyAny>>) -> PyResult<TdGains> {
    let Some(value) = value.filter(|v| !v.is_none()) else {
        return Ok(TdGains::PAPER);
    };
    let mapping = value.cast::<PyMapping>().map_err(|_| {
        PyTypeError::new_err("td_gains must be None (the paper's gains) or a mapping with keys p0, p1, p2, s1, s2")
    })?;
    for key in mapping.keys()?.iter() {
        let known = key.extract::<String>().is_ok_and(|k| TD_GAIN_KEYS.contains(&k.as_str()));
        if !known {
            return Err(ControllerError::new_err(format!(
                "td_gains has the key {}; allowed: p0, p1, p2, s1, s2",
                key.repr()?
            )));
        }
    }
    let mut gains = [0.0; 5];
    for (slot, key) in gains.iter_mut().zip(TD_GAIN_KEYS) {
        if !mapping.contains(key)? {
            return Err(ControllerError::new_err(format!(
                "td_gains needs all of p0, p1, p2, s1, s2; {key} is missing"
            )));
        }
        *slot = real_number(&mapping.get_item(key)?, &format!("td_gains[{key:?}]"))?;
    }
    let [p0, p1, p2, s1, s2] = gains;
    Ok(TdGains { p0, p1, p2, s1, s2 })
}

/// `joints` of the keyword constructor when it is not given (or None): the arm's.
const DEFAULT_JOINTS: usize = 6;

/// The joint count of the keyword constructor, refused as [`dynamic::ptppc_from_spec`] refuses it
/// (checked first, so no per-joint value is ever broadcast to a huge length).
fn joint_count(joints: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let joints = match joints {
        None => return Ok(DEFAULT_JOINTS),
        Some(joints) => integer(joints, "joints", &format!("an int from 1 to {MAX_JOINTS}"))?,
    };
    usize::try_from(joints).ok().filter(|n| (1..=MAX_JOINTS).contains(n)).ok_or_else(|| {
        config_error(ConfigError::OutOfRange {
            field: "controller.joints".into(),
            value: joints as f64,
            allowed: format!("an integer from 1 to {MAX_JOINTS}"),
        })
    })
}

/// The TD sub-steps of the keyword constructor; a value outside `u32` is refused with the message
/// the law's validation gives for any value out of range.
fn substep_count(substeps: Option<&Bound<'_, PyAny>>) -> PyResult<u32> {
    let substeps = match substeps {
        None => return Ok(1),
        Some(substeps) => integer(substeps, "td_substeps", &format!("an int from 1 to {MAX_TD_SUBSTEPS}"))?,
    };
    u32::try_from(substeps).map_err(|_| {
        config_error(ConfigError::OutOfRange {
            field: "controller.td.substeps".into(),
            value: substeps as f64,
            allowed: format!("an integer from 1 to {MAX_TD_SUBSTEPS}"),
        })
    })
}

#[pymethods]
impl Ptppc {
    /// A PTPPC of `joints` joints (1 to 8) regulating to the set point `reference_q_rad`.
    ///
    /// Per-joint values (`k`, `torque_limit_nm`, the funnel widths, `reference_q_rad`) take a
    /// sequence or one-dimensional array of `joints` numbers, or one number for every joint.
    /// `td_gains`: None for the paper's (p0 = p1 = p2 = 18, s1 = s2 = 9), or a mapping with keys
    /// p0, p1, p2, s1, s2, used on every joint. Refused parameters raise `ControllerError` with the
    /// message a scenario file with the same values gets (`controller.k[2] = -1 is out of range …`).
    #[new]
    #[pyo3(signature = (
        *,
        joints = None,
        delta,
        gamma,
        xi,
        settling_time_s,
        k,
        torque_limit_nm,
        funnel_q_initial,
        funnel_q_steady,
        funnel_x_initial,
        funnel_x_steady,
        reference_q_rad,
        td_gains = None,
        td_substeps = None
    ))]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments, one per parameter of the law.
    fn new(
        joints: Option<&Bound<'_, PyAny>>,
        delta: &Bound<'_, PyAny>,
        gamma: &Bound<'_, PyAny>,
        xi: &Bound<'_, PyAny>,
        settling_time_s: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        torque_limit_nm: &Bound<'_, PyAny>,
        funnel_q_initial: &Bound<'_, PyAny>,
        funnel_q_steady: &Bound<'_, PyAny>,
        funnel_x_initial: &Bound<'_, PyAny>,
        funnel_x_steady: &Bound<'_, PyAny>,
        reference_q_rad: &Bound<'_, PyAny>,
        td_gains: Option<&Bound<'_, PyAny>>,
        td_substeps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let joints = joint_count(joints)?;
        let delta = real_number(delta, "delta")?;
        let gamma = real_number(gamma, "gamma")?;
        let xi = real_number(xi, "xi")?;
        let settling_time_s = real_number(settling_time_s, "settling_time_s")?;
        let k = per_joint(k, "k", joints)?;
        let torque_limit_nm = per_joint(torque_limit_nm, "torque_limit_nm", joints)?;
        let funnel_q_initial = per_joint(funnel_q_initial, "funnel_q_initial", joints)?;
        let funnel_q_steady = per_joint(funnel_q_steady, "funnel_q_steady", joints)?;
        let funnel_x_initial = per_joint(funnel_x_initial, "funnel_x_initial", joints)?;
        let funnel_x_steady = per_joint(funnel_x_steady, "funnel_x_steady", joints)?;
        let reference_q_rad = per_joint(reference_q_rad, "reference_q_rad", joints)?;
        let spec = PtppcSpec {
            joints,
            delta,
            gamma,
            xi,
            settling_time_s,
            k: &k,
            torque_limit_nm: &torque_limit_nm,
            funnel_q_initial: &funnel_q_initial,
            funnel_q_steady: &funnel_q_steady,
            funnel_x_initial: &funnel_x_initial,
            funnel_x_steady: &funnel_x_steady,
            td_gains: self::td_gains(td_gains)?,
            td_substeps: substep_count(td_substeps)?,
            reference_q_rad: &reference_q_rad,
        };
        dynamic::ptppc_from_spec(&spec).map(Self::wrap).map_err(config_error)
    }

    /// The law a scenario file describes (its `[controller]` and `[reference]` tables; 6 joints).
    ///
    /// The file is read as the `controller` command reads it (a regular file of at most 1 MiB),
    /// and every refusal carries the command's message.
    #[classmethod]
    fn from_scenario(_cls: &Bound<'_, PyType>, path: PathBuf) -> PyResult<Self> {
        let text = read_scenario_text(&path).map_err(config_error)?;
        dynamic::from_toml(&text).map(Self::wrap).map_err(config_error)
    }

    /// The law a scenario's TOML text describes (its `[controller]` and `[reference]` tables; 6
    /// joints), validated with the `controller` command's rules and messages.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        dynamic::from_toml(text).map(Self::wrap).map_err(config_error)
    }

    /// Starts the law with the first sample (t0 in s, q0 in rad): returns (tau, status), tau a new
    /// float64 array in N m. A sample outside the funnels (Theorem 1) raises `ControllerError`.
    fn start<'py>(
        &mut self,
        py: Python<'py>,
        t0: &Bound<'py, PyAny>,
        q0: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Py<PyAny>)> {
        let t0 = real_number(t0, "t0")?;
        let mut angles = [0.0; MAX_JOINTS];
        read_angles(q0, "q0", self.joints, &mut angles)?;
        let mut tau = [0.0; MAX_JOINTS];
        let bits = self
            .law
            .get_mut()
            .start(t0, &angles[..self.joints], &mut tau)
            .map_err(|e| ControllerError::new_err(e.to_string()))?;
        Ok((PyArray1::from_slice(py, &tau[..self.joints]), self.status_object(py, bits)?))
    }

    /// One control step for the sample (t in s, q in rad): returns (tau, status), tau a new
    /// float64 array in N m. A non-finite or out-of-order sample yields zero torque and a
    /// rejection bit in status (no exception); a q of the wrong length raises `ControllerError`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Py<PyAny>)> {
        let t = real_number(t, "t")?;
        let mut angles = [0.0; MAX_JOINTS];
        read_angles(q, "q", self.joints, &mut angles)?;
        let mut tau = [0.0; MAX_JOINTS];
        let bits = self.law.get_mut().step(t, &angles[..self.joints], &mut tau).map_err(call_error)?;
        Ok((PyArray1::from_slice(py, &tau[..self.joints]), self.status_object(py, bits)?))
    }

    /// `step`, writing the torque into the first `joints` values of `tau_out` (a writeable
    /// one-dimensional float64 array with room for them) instead of a new array; returns the status.
    /// A refused call leaves both the law and `tau_out` unchanged.
    fn step_into(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        tau_out: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let t = real_number(t, "t")?;
        let out = tau_out.cast::<PyArray1<f64>>().map_err(|_| {
            PyTypeError::new_err(format!(
                "tau_out must be a one-dimensional numpy array of float64; got {}",
                describe_array(tau_out)
            ))
        })?;
        let room = out.len();
        if room < self.joints {
            return Err(call_error(CallError::TooShort { what: "tau_out", given: room, joints: self.joints }));
        }
        let mut angles = [0.0; MAX_JOINTS];
        read_angles(q, "q", self.joints, &mut angles)?;
        // Everything that can refuse the output is checked before the law steps. q was copied
        // first, so q may be the output array itself.
        let flags = array_flags(out);
        let mut checked = None;
        if flags & npyffi::NPY_ARRAY_WRITEABLE == 0 {
            return Err(ControllerError::new_err(format!("tau_out: {}", BorrowError::NotWriteable)));
        }
        if flags & npyffi::NPY_ARRAY_ALIGNED == 0 {
            checked = Some(out.try_readwrite().map_err(|e| ControllerError::new_err(format!("tau_out: {e}")))?);
        }
        let mut tau = [0.0; MAX_JOINTS];
        let bits = self.law.get_mut().step(t, &angles[..self.joints], &mut tau).map_err(call_error)?;
        let tau = &tau[..self.joints];
        match &mut checked {
            Some(out) => out.as_array_mut().iter_mut().zip(tau).for_each(|(slot, value)| *slot = *value),
            None => {
                // SAFETY: aligned and writeable (both checked above); no other reader or writer
                // while the view lives: see "Unchecked array access" above.
                let mut view = unsafe { out.as_array_mut() };
                view.iter_mut().zip(tau).for_each(|(slot, value)| *slot = *value);
            }
        }
        self.status_object(py, bits)
    }

    /// The last accepted step's signals: `time_s` (t − t0, s) and, as float64 arrays of `joints`
    /// values, `q_err_rad` (q̃), `x` (rad/s), `velocity_estimate_rad_s` (the TD's ω), `alpha_q`
    /// (q-funnel half-width, rad; inf for the traditional PPC) and `alpha_x` (rad/s).
    fn diagnostics<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self.law.get_mut().diagnostics();
        let dict = PyDict::new(py);
        dict.set_item("time_s", d.time_s)?;
        dict.set_item("q_err_rad", PyArray1::from_slice(py, d.q_err_rad))?;
        dict.set_item("x", PyArray1::from_slice(py, d.x))?;
        dict.set_item("velocity_estimate_rad_s", PyArray1::from_slice(py, d.velocity_estimate_rad_s))?;
        dict.set_item("alpha_q", PyArray1::from_slice(py, d.alpha_q))?;
        dict.set_item("alpha_x", PyArray1::from_slice(py, d.alpha_x))?;
        Ok(dict)
    }

    /// Forgets the start: the next sample must go through `start` again (until then `step`
    /// answers with the safe output and `Status.NOT_STARTED`).
    fn reset(&mut self) {
        self.law.get_mut().reset();
    }

    /// The joint count.
    #[getter]
    fn joints(&self) -> usize {
        self.joints
    }

    /// The law's name: `ptppc` or `traditional_ppc`.
    #[getter]
    fn law_name(&self) -> &'static str {
        self.law_name
    }

    /// Accepted steps since start.
    #[getter]
    fn steps(&mut self) -> u64 {
        self.law.get_mut().steps_and_rejections().0
    }

    /// Samples answered with the safe output (non-finite or out of order) since start.
    #[getter]
    fn rejections(&mut self) -> u64 {
        self.law.get_mut().steps_and_rejections().1
    }

    fn __repr__(&mut self) -> String {
        let (steps, rejections) = self.law.get_mut().steps_and_rejections();
        format!("Ptppc(law_name='{}', joints={}, steps={steps}, rejections={rejections})", self.law_name, self.joints)
    }
}

/// What a refused `tau_out` is, for the message: its dtype and shape, or its Python type.
fn describe_array(value: &Bound<'_, PyAny>) -> String {
    match value.cast::<PyUntypedArray>() {
        Ok(array) => {
            let dtype = array.dtype().str().map(|s| s.to_string()).unwrap_or_default();
            format!("an array of dtype {dtype} and shape {}", shape_text(array.shape()))
        }
        Err(_) => value.get_type().name().map(|n| format!("a {n}")).unwrap_or_else(|_| "another type".into()),
    }
}

/// The extension module: the `Ptppc` class, `ControllerError`, `MAX_JOINTS`, `STATUS_BITS` (the
/// contract's bits by name, from `ipc_types::status`), `PAPER_TD_GAINS` and `__version__`.
///
/// `gil_used = true`: the unchecked array access of the step path relies on the GIL, so a
/// free-threaded interpreter turns its GIL on when it loads this module.
#[pymodule(gil_used = true)]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Ptppc>()?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("MAX_JOINTS", MAX_JOINTS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let bits = PyDict::new(py);
    for (name, value) in STATUS_BITS {
        bits.set_item(name, value)?;
    }
    m.add("STATUS_BITS", bits)?;
    let gains = PyDict::new(py);
    let TdGains { p0, p1, p2, s1, s2 } = TdGains::PAPER;
    for (key, value) in TD_GAIN_KEYS.into_iter().zip([p0, p1, p2, s1, s2]) {
        gains.set_item(key, value)?;
    }
    m.add("PAPER_TD_GAINS", gains)?;
    Ok(())
}
