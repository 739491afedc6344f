//! The stack's high-water mark on the device, shared by both firmwares.

use cortex_m_rt::STACK_PAINT_VALUE;

extern "C" {
    // From cortex-m-rt's link.x: the stack grows down from `_stack_start` (the end of RAM)
    // towards `_stack_end` (the end of .bss), a range the `paint-stack` feature fills with
    // STACK_PAINT_VALUE before `main`.
    static _stack_start: u32;
    static _stack_end: u32;
}

/// The lowest word of the painted stack that the program has written so far, and the painted
/// range's top and bottom. A word the program wrote with the paint's own value would be
/// missed: the depth is exact up to that.
pub fn low_water() -> (usize, usize, usize) {
    let top = core::ptr::addr_of!(_stack_start) as usize;
    let bottom = core::ptr::addr_of!(_stack_end) as usize;
    let mut addr = bottom;
    // SAFETY: every word of [bottom, top) is RAM that the startup code painted; reading it
    // races with nothing (one core, no interrupts enabled).
    while addr < top && unsafe { core::ptr::read_volatile(addr as *const u32) } == STACK_PAINT_VALUE
    {
        addr += 4;
    }
    (addr, top, bottom)
}

/// Bytes of stack used so far (from the top to the lowest word written), and bytes painted.
pub fn peak() -> (usize, usize) {
    let (low, top, bottom) = low_water();
    (top - low, top - bottom)
}
