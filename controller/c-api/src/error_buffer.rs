//! Messages into a caller's buffer: NUL-terminated, cut at a character boundary when the buffer
//! is short, nothing written when it is NULL or empty.

use std::ffi::c_char;

/// Writes `message` into `buffer` (of `capacity` bytes, NUL included).
///
/// # Safety
/// `buffer` is NULL or valid for `capacity` bytes of writes.
pub(crate) unsafe fn write_message(buffer: *mut c_char, capacity: usize, message: &str) {
    if buffer.is_null() || capacity == 0 {
        return;
    }
    let mut end = message.len().min(capacity - 1);
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    // SAFETY: `end < capacity` bytes and the NUL at `end` lie inside the caller's buffer.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr(), buffer.cast::<u8>(), end);
        *buffer.add(end) = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_buffer_gets_a_cut_message_that_is_still_valid_utf8_and_terminated() {
        let mut buf = [1 as c_char; 6];
        // SAFETY: the buffer has 6 bytes.
        unsafe { write_message(buf.as_mut_ptr(), buf.len(), "α⁰ too big") };
        let bytes: Vec<u8> = buf.iter().map(|&c| c as u8).collect();
        let text = std::ffi::CStr::from_bytes_until_nul(&bytes).unwrap().to_str().unwrap();
        assert_eq!(text, "α⁰", "5 bytes fit; the space would be the 6th with the NUL");
        // SAFETY: NULL is allowed.
        unsafe { write_message(std::ptr::null_mut(), 10, "x") };
    }
}
