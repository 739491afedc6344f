//! Updates never allocate: a counting global allocator sees no allocation during a million
//! updates of every learner, with array storage and with Vec storage alike.
//!
//! Only the test's own thread is counted: the harness's threads may allocate meanwhile (a
//! process-wide count failed once on a loaded machine, with no change to any update).

use anticipate::{ExtremumMemory, Forgetting, ManyParams, Params, SoftmaxMean, Spectrum};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // `const` and without destructor: reading it never allocates, so the allocator may.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // During a thread's teardown the slot may be gone; those allocations are not ours.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn updates_do_not_allocate() {
    let f = Forgetting::Discount { gamma: 0.9 };
    let mut fixed = Params::new()
        .forgetting(f)
        .build::<f32, _>([0.0f32; 3])
        .unwrap();
    let mut dynamic = Params::new()
        .forgetting(Forgetting::Power { gamma: 0.9 })
        .build::<f64, _>(vec![0.0; 3])
        .unwrap();
    let mut mean = SoftmaxMean::new(400.0, f, vec![0.0; 3]).unwrap();
    let mut extreme = ExtremumMemory::new(0.1, vec![0.0; 3]).unwrap();
    let mut spectrum = Spectrum::new([-400.0, 0.0, 400.0], f, [0.0; 3]).unwrap();
    let mut many = ManyParams::new().build::<f64, _, 8>(vec![0.0; 3]).unwrap();
    // The counter sees this thread's allocations (or the test could not fail).
    let probe = allocations();
    drop(std::hint::black_box(vec![0u8; 16]));
    assert_eq!(allocations(), probe + 1);
    let before = allocations();
    for t in 0..1_000_000u32 {
        let s = (t % 1000) as f64;
        let r = if t % 97 == 0 { 1.0 } else { 0.0 };
        let x = [s, -s, 0.5 * s];
        fixed
            .update_dt(&[s as f32, -s as f32, 0.5 * s as f32], r as f32, 0.5)
            .unwrap();
        dynamic.update(&x, r).unwrap();
        mean.update(&x, r).unwrap();
        extreme.update(&x).unwrap();
        spectrum.update_dt(&x, r, 2.0).unwrap();
        // Bumps near 250 and 750 and a dip near 500: entries are made, confirmed, merged.
        let bumps = (-(((t % 1000) as f64 - 250.0) / 20.0).powi(2)).exp()
            + (-(((t % 1000) as f64 - 750.0) / 20.0).powi(2)).exp()
            - (-(((t % 1000) as f64 - 500.0) / 20.0).powi(2)).exp();
        many.update(&x, bumps).unwrap();
        // Errors do not allocate either.
        assert!(dynamic.update(&[f64::NAN, 0.0, 0.0], r).is_err());
    }
    assert_eq!(allocations(), before, "an update allocated");
    // The stream did exercise the entries.
    assert!(many.len() >= 3, "{}", many.len());
}
