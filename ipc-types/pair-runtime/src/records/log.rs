//! An append-only record log shared by one producer (the 1 kHz loop) and one consumer (the
//! record writer thread), without locks: the loop writes slot `n` and then publishes `len = n + 1`
//! with release ordering; the writer reads every slot below the `len` it loaded with acquire
//! ordering. A published slot is never written again, so the writer may read it while the loop
//! goes on appending.
//!
//! Every slot is allocated and touched when the log is made, so appending never allocates and
//! never page-faults (and memory locking covers the whole log).

use std::cell::UnsafeCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The shared slots and the number published.
struct Slots<T> {
    slots: Box<[UnsafeCell<T>]>,
    len: AtomicUsize,
}

// SAFETY: slots below `len` are only read (by any thread) and slot `len` is only written by the
// one `RecordSink`, before `len` is raised past it with release ordering; readers load `len`
// with acquire ordering. So no slot is read and written at once.
unsafe impl<T: Send> Sync for Slots<T> {}

/// The loop's end: appends records. There is exactly one per log.
pub struct RecordSink<T> {
    shared: Arc<Slots<T>>,
    /// Our own copy of `len` (only this end changes it).
    len: usize,
}

/// The writer's end: reads the records published so far. Cloning it gives another reader.
#[derive(Clone)]
pub struct RecordSource<T> {
    shared: Arc<Slots<T>>,
}

/// A log with room for `capacity` records, every slot filled with `blank` (which touches its
/// pages): the producer's and the consumer's ends.
pub fn record_log<T: Copy + Send>(capacity: usize, blank: T) -> (RecordSink<T>, RecordSource<T>) {
    let slots: Box<[UnsafeCell<T>]> = (0..capacity).map(|_| UnsafeCell::new(blank)).collect();
    let shared = Arc::new(Slots { slots, len: AtomicUsize::new(0) });
    (RecordSink { shared: shared.clone(), len: 0 }, RecordSource { shared })
}

impl<T: Copy> RecordSink<T> {
    /// Appends `record`; `false` (and nothing stored) when the log is full. Real-time safe: one
    /// store into a preallocated slot and one atomic store.
    #[inline]
    pub fn push(&mut self, record: T) -> bool {
        let Some(slot) = self.shared.slots.get(self.len) else { return false };
        // SAFETY: slot `len` is not yet published, so no reader touches it, and only this sink
        // (there is one per log, and `push` takes `&mut self`) writes slots.
        unsafe { *slot.get() = record };
        self.len += 1;
        self.shared.len.store(self.len, Ordering::Release);
        true
    }

    /// Records appended so far.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing was appended yet.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many records the log holds at most.
    pub fn capacity(&self) -> usize {
        self.shared.slots.len()
    }

    /// The records appended so far.
    pub fn records(&self) -> &[T] {
        // SAFETY: the first `len` slots are published and never written again.
        unsafe { published(&self.shared, self.len) }
    }
}

impl<T: Copy> RecordSource<T> {
    /// The records published so far (a snapshot: later ones follow on the next call).
    pub fn published(&self) -> &[T] {
        let len = self.shared.len.load(Ordering::Acquire);
        // SAFETY: `len` was loaded with acquire ordering after the sink released it, so the
        // first `len` slots are fully written, and they are never written again.
        unsafe { published(&self.shared, len) }
    }
}

/// The first `len` slots as a slice.
///
/// # Safety
/// The first `len` slots must be published (written, then `len` released) and `len` must not
/// exceed the capacity.
unsafe fn published<T>(shared: &Slots<T>, len: usize) -> &[T] {
    let slots = &shared.slots[..len];
    // SAFETY: `UnsafeCell<T>` has the layout of `T`, and the caller guarantees no slot in this
    // range is written while the slice lives.
    unsafe { std::slice::from_raw_parts(slots.as_ptr().cast::<T>(), len) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_log_refuses_further_records_and_keeps_the_ones_it_has() {
        let (mut sink, source) = record_log(3, 0u64);
        assert!(sink.push(1) && sink.push(2) && sink.push(3));
        assert!(!sink.push(4), "full");
        assert_eq!(source.published(), &[1, 2, 3]);
        assert_eq!(sink.records(), &[1, 2, 3]);
    }

    #[test]
    fn a_reader_on_another_thread_sees_every_record_in_order_while_they_are_appended() {
        let n = 200_000usize;
        let (mut sink, source) = record_log(n, [0u64; 4]);
        let reader = std::thread::spawn(move || {
            let mut seen = 0;
            while seen < n {
                let records = source.published();
                for (i, r) in records.iter().enumerate().skip(seen) {
                    assert_eq!(*r, [i as u64; 4], "record {i} torn or out of order");
                }
                seen = records.len();
            }
        });
        for i in 0..n {
            assert!(sink.push([i as u64; 4]));
        }
        reader.join().unwrap();
    }
}
