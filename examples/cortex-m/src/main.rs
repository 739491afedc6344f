//! The same program on the Cortex-M4F (under QEMU's mps2-an386, output and exit status over
//! semihosting) and on the host (stdout): see the library's docs for what it computes. Lines
//! that only one of them can write start with `device:` or `host:`; every other line must be
//! the same bytes on both, which `check.sh` verifies.

#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use anticipate_cortex_m::{learn_many, learn_paper, run, Failure, Fingerprint, Many, Paper};
use core::fmt::Write;

/// The run both targets share, after learning alone (`paper`, `many`). Returns whether every
/// check held.
#[inline(never)]
fn program<W: Write>(out: &mut W, paper: &Paper, many: &Many) -> Result<bool, Failure> {
    let outcome = run(out, true)?;
    let same = Fingerprint::of(paper)? == outcome.paper && Fingerprint::of(many)? == outcome.many;
    writeln!(
        out,
        "the same stream without the NaN and without output ends in the same states: {}",
        if same { "yes" } else { "NO" }
    )?;
    Ok(same && outcome.ok())
}

/// [`learn_paper`] in a frame of its own, so that the device can measure the stack that
/// it takes.
#[inline(never)]
fn quiet_paper() -> Result<Paper, Failure> {
    Ok(learn_paper()?)
}

/// [`learn_many`] in a frame of its own.
#[inline(never)]
fn quiet_many() -> Result<Many, Failure> {
    Ok(learn_many()?)
}

#[cfg(target_os = "none")]
mod stack;

#[cfg(target_os = "none")]
mod device {
    use super::{program, quiet_many, quiet_paper};
    use anticipate_cortex_m::write_sizes;
    use core::fmt::{self, Write};
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use panic_halt as _;

    /// Runs `f` and measures the stack it takes below the stack pointer of its caller. If `f`
    /// went no deeper than the program had already been, that depth is only an upper bound
    /// (the flag is false).
    fn measured<T>(f: impl FnOnce() -> T) -> (T, usize, bool) {
        let sp = cortex_m::register::msp::read() as usize;
        let (before, ..) = crate::stack::low_water();
        let result = f();
        let (after, ..) = crate::stack::low_water();
        (result, sp.saturating_sub(after), after < before)
    }

    #[entry]
    fn main() -> ! {
        let (paper, paper_stack) = {
            let (r, used, exact) = measured(quiet_paper);
            (r, (used, exact))
        };
        let (many, many_stack) = {
            let (r, used, exact) = measured(quiet_many);
            (r, (used, exact))
        };
        let ok = match hio::hstdout() {
            Ok(mut out) => {
                let result = paper.and_then(|p| many.and_then(|m| program(&mut out, &p, &m)));
                let (peak, painted) = crate::stack::peak();
                let written = (|| -> fmt::Result {
                    write_sizes(&mut out, "device:")?;
                    for (what, (used, exact)) in [
                        ("the paper's system (build, then the stream)", paper_stack),
                        ("ManyRewards (build, then the stream)", many_stack),
                    ] {
                        let bound = if exact { "" } else { "at most " };
                        writeln!(
                            out,
                            "device: stack below the caller for {what}: {bound}{used} bytes"
                        )?;
                    }
                    writeln!(
                        out,
                        "device: peak stack of the whole program: {} bytes (of {} painted)",
                        peak, painted
                    )
                })();
                match result {
                    Ok(ok) => ok && written.is_ok(),
                    Err(e) => {
                        let _ = writeln!(out, "FAILED: {e}");
                        false
                    }
                }
            }
            Err(()) => false,
        };
        debug::exit(if ok {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        // Without a debugger or QEMU to stop it, the core waits here.
        loop {
            core::hint::spin_loop();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    let mut out = String::new();
    let result = quiet_paper().and_then(|p| quiet_many().and_then(|m| program(&mut out, &p, &m)));
    let sizes = anticipate_cortex_m::write_sizes(&mut out, "host:");
    let ok = match result {
        Ok(ok) => ok && sizes.is_ok(),
        Err(e) => {
            let _ = writeln!(out, "FAILED: {e}");
            false
        }
    };
    print!("{out}");
    if ok {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::FAILURE
    }
}
