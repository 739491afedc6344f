//! The `anticipate` command's machinery: the paper's robot experiment ([`koala`]), its
//! figures ([`plot`]), and the command-line arguments ([`cli`]).

#![deny(missing_docs)]

pub mod cli;
pub mod koala;
pub mod plot;
