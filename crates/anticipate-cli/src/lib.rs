//! The `anticipate` command's machinery: the paper's robot experiment ([`koala`]), its
//! figures ([`plot`]), the reproduction study ([`study`]), and the command-line arguments
//! ([`cli`]).

#![deny(missing_docs)]

pub mod cli;
pub mod compare;
pub mod input;
pub mod koala;
pub mod learn;
pub mod plot;
pub mod study;
