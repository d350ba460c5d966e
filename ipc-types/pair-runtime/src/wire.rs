//! The contract's samples as iceoryx2 payloads.
//!
//! The contract crate has no dependency, so its types cannot derive iceoryx2's `ZeroCopySend`;
//! a transparent wrapper registers them here under the contract's type names (`WirePayload`).

use iceoryx2::prelude::ZeroCopySend;
use ipc_types::WirePayload;

/// A contract sample as it sits in shared memory: the same bytes, registered with iceoryx2 under
/// `T::TYPE_NAME`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Wire<T>(pub T);

// SAFETY: `Wire<T>` is `repr(transparent)` over a `WirePayload`, which is `repr(C)` plain numbers
// with the C header's layout (the contract's safety requirement), so its bytes may be shared.
unsafe impl<T: WirePayload> ZeroCopySend for Wire<T> {
    unsafe fn type_name() -> &'static str {
        T::TYPE_NAME
    }
}
