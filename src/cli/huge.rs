//! The binary's allocator during the set-up: the system's, except that while it is on, an
//! allocation of `LARGE` bytes or more (a dense mesh's arrays) is a mapping of its own, aligned
//! to and advised for transparent huge pages, so that writing it first costs one page fault a
//! 2 MiB instead of one a 4 KiB (on Linux with the kernel's THP mode `madvise` or `always`).
//! The 1M-triangle sphere's meshes 65 -> 54 ms, start to the first frame ready 104 -> 99 ms
//! (medians of 30 alternating runs). `render` turns it off once its first scene is uploaded,
//! and every other command at its start (`stop`): a frame's large buffers are then the system
//! allocator's, reused without a fresh mapping's faults and zeroing each time. The mappings are remembered in a fixed
//! table, so that each block goes back to whichever allocator made it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A transparent huge page.
const HUGE: usize = 2 << 20;
/// Allocations from this size on are mapped on their own while the allocator is on.
const LARGE: usize = 8 << 20;
/// The most mappings alive at once (more are the system allocator's).
const SLOTS: usize = 64;

static ON: AtomicBool = AtomicBool::new(true);
/// The start of each live mapping; 0: a free slot.
static MAPPED: [AtomicUsize; SLOTS] = [const { AtomicUsize::new(0) }; SLOTS];

/// From now on every allocation is the system allocator's (mappings made before are still
/// unmapped when freed).
pub fn stop() {
    ON.store(false, Ordering::Relaxed);
}

pub struct HugeForLarge;

fn mapped_len(size: usize) -> usize {
    size.div_ceil(HUGE) * HUGE
}

/// A mapping of `len` bytes (a multiple of `HUGE`) aligned to `HUGE`, advised for huge pages;
/// None where the kernel refuses.
fn map(len: usize) -> Option<usize> {
    // Room to align the start to a huge page; the slack either side is unmapped again.
    let reserve = len.checked_add(HUGE)?;
    // SAFETY: a fresh private anonymous mapping; nothing else is touched.
    let raw = unsafe {
        libc::mmap(
            std::ptr::null_mut(),
            reserve,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        )
    };
    if raw == libc::MAP_FAILED {
        return None;
    }
    let start = raw as usize;
    let aligned = start.div_ceil(HUGE) * HUGE;
    let (head, tail) = (aligned - start, start + reserve - (aligned + len));
    // SAFETY: the parts of the fresh mapping before and after the aligned run; the advice
    // concerns the run only (a kernel without THP ignores it).
    unsafe {
        if head > 0 {
            libc::munmap(raw, head);
        }
        if tail > 0 {
            libc::munmap((aligned + len) as *mut libc::c_void, tail);
        }
        libc::madvise(aligned as *mut libc::c_void, len, libc::MADV_HUGEPAGE);
    }
    Some(aligned)
}

/// A recorded mapping for `layout`, where the allocator is on, the block is large and a slot
/// and the mapping can be had.
fn mapping(layout: Layout) -> Option<*mut u8> {
    if !ON.load(Ordering::Relaxed) || layout.size() < LARGE || layout.align() > HUGE {
        return None;
    }
    let len = mapped_len(layout.size());
    let slot = MAPPED.iter().find(|s| s.load(Ordering::Relaxed) == 0)?;
    let at = map(len)?;
    if slot.compare_exchange(0, at, Ordering::AcqRel, Ordering::Relaxed).is_ok() {
        return Some(at as *mut u8);
    }
    // The slot was taken meanwhile: the system allocator's after all.
    // SAFETY: the mapping just made, unused.
    unsafe { libc::munmap(at as *mut libc::c_void, len) };
    None
}

/// Forgets the mapping at `ptr`, if it is one of ours: whether it was.
fn forget(ptr: *mut u8) -> bool {
    let at = ptr as usize;
    MAPPED
        .iter()
        .any(|slot| slot.compare_exchange(at, 0, Ordering::AcqRel, Ordering::Relaxed).is_ok())
}

// SAFETY: every block handed out is either the system allocator's (returned to it) or a
// private anonymous mapping of `mapped_len(size)` bytes aligned to `HUGE`, recorded in
// `MAPPED` until it is freed and unmapped with that length; a mapping is zeroed, readable
// and writable, and aligned beyond any alignment it is used for.
unsafe impl GlobalAlloc for HugeForLarge {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        match mapping(layout) {
            Some(ptr) => ptr,
            // SAFETY: forwarded as given.
            None => unsafe { System.alloc(layout) },
        }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        match mapping(layout) {
            // A fresh mapping reads as zeros.
            Some(ptr) => ptr,
            // SAFETY: forwarded as given.
            None => unsafe { System.alloc_zeroed(layout) },
        }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if forget(ptr) {
            // SAFETY: `ptr` is a mapping `alloc` made for this layout's size.
            unsafe { libc::munmap(ptr as *mut libc::c_void, mapped_len(layout.size())) };
            return;
        }
        // SAFETY: forwarded as given.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let ours = MAPPED.iter().any(|s| s.load(Ordering::Relaxed) == ptr as usize);
        let goes_large = ON.load(Ordering::Relaxed) && new_size >= LARGE;
        if !ours && !goes_large {
            // SAFETY: forwarded as given.
            return unsafe { System.realloc(ptr, layout, new_size) };
        }
        if ours && mapped_len(new_size) == mapped_len(layout.size()) {
            return ptr;
        }
        let Ok(new_layout) = Layout::from_size_align(new_size, layout.align()) else {
            return std::ptr::null_mut();
        };
        // SAFETY: a new block, as many of the old one's bytes as both hold copied, the old
        // block freed by the allocator that made it.
        unsafe {
            let new = self.alloc(new_layout);
            if !new.is_null() {
                std::ptr::copy_nonoverlapping(ptr, new, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
            new
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_are_aligned_zeroed_kept_and_freed_by_whichever_allocator_made_them() {
        let a = HugeForLarge;
        let big = Layout::from_size_align(LARGE + 12345, 8).unwrap();
        // SAFETY: the blocks are used within their layouts and freed with them.
        unsafe {
            let p = a.alloc_zeroed(big);
            assert!(!p.is_null() && p as usize % HUGE == 0, "a huge-page mapping");
            assert!(std::slice::from_raw_parts(p, big.size()).iter().all(|&b| b == 0));
            p.write_bytes(7, big.size());
            // Grown within its mapping, then beyond it: the bytes stay.
            let q = a.realloc(p, big, big.size() + 100);
            assert_eq!(q, p, "room in the last huge page");
            let grown = Layout::from_size_align(big.size() + 100, 8).unwrap();
            let r = a.realloc(q, grown, 3 * LARGE);
            assert!(std::slice::from_raw_parts(r, big.size()).iter().all(|&b| b == 7));
            let large = Layout::from_size_align(3 * LARGE, 8).unwrap();
            // Shrunk below LARGE: the system's now, with the bytes.
            let s = a.realloc(r, large, 1000);
            assert!(!MAPPED.iter().any(|m| m.load(Ordering::Relaxed) == s as usize));
            assert!(std::slice::from_raw_parts(s, 1000).iter().all(|&b| b == 7));
            a.dealloc(s, Layout::from_size_align(1000, 8).unwrap());
            // A mapping made before `stop` is still unmapped after it (the table knows it).
            let m = a.alloc(big);
            assert!(MAPPED.iter().any(|x| x.load(Ordering::Relaxed) == m as usize));
            stop();
            let n = a.alloc(big);
            assert!(!MAPPED.iter().any(|x| x.load(Ordering::Relaxed) == n as usize), "stopped");
            a.dealloc(m, big);
            a.dealloc(n, big);
            assert!(!MAPPED.iter().any(|x| x.load(Ordering::Relaxed) == m as usize));
            ON.store(true, Ordering::Relaxed);
        }
    }
}
