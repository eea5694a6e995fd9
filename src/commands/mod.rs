//! The subcommands of the `dacr` binary, one module each.

/// Prints a line on stdout; a closed pipe (`dacr ... | head`) is not an error.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod kinematics;
pub mod plan;
pub mod scenario;
pub mod sweep;
pub mod workspace;
