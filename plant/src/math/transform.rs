//! Plücker transforms between frames.

use super::kernel::{M3, Rigid, SV, Sym6, V3};
use super::rotation::Rotation;
use super::{Matrix3, Matrix6, Vector3, Vector6};

/// Plücker transform `ᴮX_A` between two frames.
///
/// Stored as `E = ᴮR_A` (turns A-coordinates into B-coordinates) and `r`, B's origin in A coordinates
/// (m). As 6×6 matrices, `ᴮX_A = [E 0; −E[r]× E]` for motion vectors and `ᴮX*_A = [E −E[r]×; 0 E]` for
/// force vectors (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §2.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub(crate) e: Rotation,
    pub(crate) r: V3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity transform (B = A).
    pub const IDENTITY: Transform = Transform { e: Rotation::General(M3::IDENTITY), r: V3::ZERO };

    /// From `E = ᴮR_A` and `r` = B's origin in A coordinates (m).
    pub fn new(rotation: &Matrix3, translation: &Vector3) -> Self {
        Self { e: Rotation::General(M3::from_na(rotation)), r: V3::from_na(translation) }
    }

    /// To a frame B whose axes, expressed in A, are the columns of `b_axes_in_a` (= ᴬR_B) and whose
    /// origin is at `b_origin_in_a` (m, A coordinates). This is how URDF origins are written.
    pub fn from_pose(b_axes_in_a: &Matrix3, b_origin_in_a: &Vector3) -> Self {
        Self { e: Rotation::General(M3::from_na(b_axes_in_a).transpose()), r: V3::from_na(b_origin_in_a) }
    }

    /// `E = ᴮR_A`.
    pub fn rotation(&self) -> Matrix3 {
        self.e.matrix().to_na()
    }

    /// `r`: B's origin in A coordinates (m).
    pub fn translation(&self) -> Vector3 {
        self.r.to_na()
    }

    /// `ᴮX_A m` for a motion vector in A coordinates: `[E ω; E (v − r × ω)]`.
    pub fn apply_motion(&self, m: &Vector6) -> Vector6 {
        self.motion(&SV::from_na(m)).to_na()
    }

    /// `ᴬX_B m = (ᴮX_A)⁻¹ m` for a motion vector in B coordinates: `[Eᵀ ω; Eᵀ v + r × Eᵀ ω]`.
    pub fn inverse_apply_motion(&self, m: &Vector6) -> Vector6 {
        self.inv_motion(&SV::from_na(m)).to_na()
    }

    /// `ᴮX*_A f` for a force vector in A coordinates: `[E (n − r × f); E f]`.
    pub fn apply_force(&self, f: &Vector6) -> Vector6 {
        self.force(&SV::from_na(f)).to_na()
    }

    /// `(ᴮX_A)ᵀ f = ᴬX*_B f` for a force vector in B coordinates: `[Eᵀ n + r × Eᵀ f; Eᵀ f]`.
    /// Moves a force (or momentum) from the child frame B to the parent frame A.
    pub fn transpose_apply_force(&self, f: &Vector6) -> Vector6 {
        self.tr_force(&SV::from_na(f)).to_na()
    }

    /// Composition `ᶜX_A = ᶜX_B ᴮX_A` where `self = ᶜX_B` and `inner = ᴮX_A`:
    /// `E = E_CB E_BA`, `r = r_BA + E_BAᵀ r_CB`.
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform { e: self.e.compose(&inner.e), r: inner.r + inner.e.tr_mul_v(&self.r) }
    }

    /// The inverse `ᴬX_B`: `E' = Eᵀ`, `r' = −E r`.
    pub fn inverse(&self) -> Transform {
        Transform { e: self.e.transpose(), r: -self.e.mul_v(&self.r) }
    }

    /// Congruence `ᴮX_Aᵀ I ᴮX_A`: a symmetric spatial inertia (rigid or articulated) given in B
    /// coordinates, expressed in A coordinates (kg, kg m, kg m²).
    pub fn inertia_to_parent(&self, inertia: &Matrix6) -> Matrix6 {
        self.sym_to_parent(&Sym6::from_na(inertia)).to_na()
    }

    /// The 6×6 motion-transform matrix `[E 0; −E[r]× E]` (for tests and diagnostics).
    pub fn to_motion_matrix(&self) -> Matrix6 {
        let e = self.e.matrix().to_na();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-e * M3::skew(&self.r).to_na()));
        out
    }

    /// `ᴮX_A m` (kernel form).
    #[inline(always)]
    pub(crate) fn motion(&self, m: &SV) -> SV {
        SV { ang: self.e.mul_v(&m.ang), lin: self.e.mul_v(&(m.lin - self.r.cross(&m.ang))) }
    }

    /// `ᴬX_B m` (kernel form).
    #[inline(always)]
    pub(crate) fn inv_motion(&self, m: &SV) -> SV {
        let w = self.e.tr_mul_v(&m.ang);
        SV { ang: w, lin: self.e.tr_mul_v(&m.lin) + self.r.cross(&w) }
    }

    /// `ᴮX*_A f` (kernel form).
    #[inline(always)]
    pub(crate) fn force(&self, f: &SV) -> SV {
        SV { ang: self.e.mul_v(&(f.ang - self.r.cross(&f.lin))), lin: self.e.mul_v(&f.lin) }
    }

    /// `ᴮX_Aᵀ f` (kernel form).
    #[inline(always)]
    pub(crate) fn tr_force(&self, f: &SV) -> SV {
        let fl = self.e.tr_mul_v(&f.lin);
        SV { ang: self.e.tr_mul_v(&f.ang) + self.r.cross(&fl), lin: fl }
    }

    /// `ᴮX_Aᵀ I ᴮX_A` for a general symmetric inertia, in 3×3 blocks: first the rotation
    /// `I' = [Eᵀ a E, Eᵀ b E; ·, Eᵀ c E]`, then the shift by `r`:
    /// `[a' − b'[r]× − (b'[r]×)ᵀ − [r]×c'[r]×,  b' + [r]×c';  ·,  c']`.
    #[inline(always)]
    pub(crate) fn sym_to_parent(&self, i: &Sym6) -> Sym6 {
        let a1 = self.e.sym_congruence(&i.a);
        let b1 = self.e.congruence(&i.b);
        let c1 = self.e.sym_congruence(&i.c);
        // Products with [r]× as cross products (M [r]× has rows m_k × r; [r]× c' has columns r × c'_k).
        let b1_rx = b1.mul_skew(&self.r);
        let rx_c1 = c1.skew_mul_sym(&self.r);
        Sym6 { a: a1 - b1_rx - b1_rx.transpose() - rx_c1.mul_skew(&self.r), b: b1 + rx_c1, c: c1 }
    }

    /// `ᴮX_Aᵀ I ᴮX_A` for a rigid-body inertia (Featherstone 2008, Table 2.5): `h' = Eᵀ h + m r`,
    /// `Ī' = Eᵀ Ī E − [r]×[Eᵀh]× − [h']×[r]×`, with `[a]×[b]× = b aᵀ − (a·b) 1`.
    #[inline(always)]
    pub(crate) fn rigid_to_parent(&self, i: &Rigid) -> Rigid {
        let r = &self.r;
        let eh = self.e.tr_mul_v(&i.h);
        let h = eh + *r * i.mass;
        let cross_terms = M3::outer(&eh, r) + M3::outer(r, &h) - M3::IDENTITY * (r.dot(&eh) + h.dot(r));
        Rigid { mass: i.mass, h, i: self.e.sym_congruence(&i.i) - cross_terms }
    }
}
