//! The paper's system alone, as a robot's firmware would hold it: the robot's stream, the
//! learner, and its six learned sensations printed as hex bits (integer formatting only, no
//! float printing, no serde). It measures what embedding the learner costs in flash and stack;
//! `check.sh` checks that its bits are the ones the full example prints.

#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

use anticipate::Output;
use anticipate_cortex_m::learn_paper;

/// The six outputs' bits after the stream, in [`Output::ALL`]'s order; `None` if the learner
/// refused a sample.
fn learned() -> Option<[u32; 6]> {
    let paper = learn_paper().ok()?;
    Some(Output::ALL.map(|o| paper.get(o)[0].to_bits()))
}

#[cfg(target_os = "none")]
#[path = "../stack.rs"]
mod stack;

#[cfg(target_os = "none")]
mod device {
    use core::fmt::Write;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use panic_halt as _;

    #[entry]
    fn main() -> ! {
        let bits = super::learned();
        let (used, _) = super::stack::peak();
        let written = hio::hstdout().is_ok_and(|mut out| {
            bits.map_or(Ok(()), |b| writeln!(out, "{}", super::Line(b)))
                .and_then(|()| {
                    writeln!(
                        out,
                        "device: minimal peak stack after learning (before printing): {used} bytes"
                    )
                })
                .is_ok()
        });
        debug::exit(if bits.is_some() && written {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        loop {
            core::hint::spin_loop();
        }
    }
}

/// The line both targets print.
struct Line([u32; 6]);

impl core::fmt::Display for Line {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("minimal paper")?;
        self.0.iter().try_for_each(|b| write!(f, " {b:08x}"))
    }
}

#[cfg(not(target_os = "none"))]
fn main() -> std::process::ExitCode {
    match learned() {
        Some(b) => {
            println!("{}", Line(b));
            std::process::ExitCode::SUCCESS
        }
        None => std::process::ExitCode::FAILURE,
    }
}
