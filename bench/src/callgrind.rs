//! Valgrind's client requests to callgrind, as `valgrind/callgrind.h` issues them: collect the
//! instructions of chosen stretches of code only, and dump each stretch's count as a part of the
//! output file, so that single calls can be counted.
//!
//! Outside valgrind every request is a few no-op instructions (the "magic sequence" rotates a
//! register by 128 bits in all and exchanges a register with itself), so a program that issues
//! them runs natively unchanged. Requests exist on x86-64 only here; elsewhere they do nothing.

/// `VG_USERREQ_TOOL_BASE('C', 'T')`: callgrind's first request.
const CALLGRIND_BASE: u64 = ((b'C' as u64) << 24) | ((b'T' as u64) << 16);
/// `VG_USERREQ__DUMP_STATS`.
const DUMP_STATS: u64 = CALLGRIND_BASE;
/// `VG_USERREQ__TOGGLE_COLLECT`.
const TOGGLE_COLLECT: u64 = CALLGRIND_BASE + 2;
/// `VG_USERREQ__RUNNING_ON_VALGRIND`, valgrind's core request.
const RUNNING_ON_VALGRIND: u64 = 0x1001;

/// Issues client request `request` with no arguments; returns valgrind's answer, or 0 when the
/// program does not run under valgrind.
#[inline(always)]
fn client_request(request: u64) -> u64 {
    #[cfg(target_arch = "x86_64")]
    {
        let args: [u64; 6] = [request, 0, 0, 0, 0, 0];
        let mut result: u64 = 0;
        // SAFETY: the sequence valgrind recognises (valgrind.h, amd64-linux): rdi rotated by
        // 3 + 13 + 61 + 51 = 128 bits is unchanged and `xchg rbx, rbx` changes nothing, so natively
        // it has no effect; valgrind reads the six words at rax and writes its answer to rdx.
        unsafe {
            std::arch::asm!(
                "rol rdi, 3",
                "rol rdi, 13",
                "rol rdi, 61",
                "rol rdi, 51",
                "xchg rbx, rbx",
                inout("rdx") result,
                in("rax") args.as_ptr(),
                inout("rdi") 0u64 => _,
                options(nostack),
            );
        }
        result
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = request;
        0
    }
}

/// Whether this program runs under valgrind.
pub fn running_on_valgrind() -> bool {
    client_request(RUNNING_ON_VALGRIND) != 0
}

/// Switches callgrind's collection on or off (`CALLGRIND_TOGGLE_COLLECT`); started with
/// `--collect-atstart=no`, a pair of toggles collects exactly the code between them.
#[inline(always)]
pub fn toggle_collect() {
    client_request(TOGGLE_COLLECT);
}

/// Writes what was collected since the last dump as a new part of the output and zeroes the
/// counts (`CALLGRIND_DUMP_STATS`; with `--combine-dumps=yes` every part goes into one file).
#[inline(never)]
pub fn dump_stats() {
    client_request(DUMP_STATS);
}
