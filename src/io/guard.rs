//! Panics ⇒ errors at the run boundary.
//!
//! A panic inside the physics or the geometry (rapier, parry) caused by an input must
//! end that run with an error naming the input, never with a backtrace. `catch` runs a
//! closure and turns a panic into its message; `quiet_panics` replaces the default
//! hook (which prints the panic and a backtrace) by one that only records the message
//! and place for `catch` to report.

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};

thread_local! {
    static LAST: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Replaces the panic hook: panics print nothing and are reported by `catch`.
pub fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        let place = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        LAST.with(|last| *last.borrow_mut() = Some(format!("{}{place}", payload_message(info.payload()))));
    }));
}

fn payload_message(payload: &dyn std::any::Any) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "a panic without a message".into())
}

/// Runs `f`; a panic becomes `Err` with its message (and place, under `quiet_panics`).
pub fn catch<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    LAST.with(|last| last.borrow_mut().take());
    catch_unwind(AssertUnwindSafe(f))
        .map_err(|payload| LAST.with(|last| last.borrow_mut().take()).unwrap_or_else(|| payload_message(&*payload)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_its_message() {
        quiet_panics();
        let result: Result<(), String> = catch(|| panic!("the boom is {} m", 5));
        let message = result.unwrap_err();
        assert!(message.starts_with("the boom is 5 m"), "{message}");
        assert!(message.contains("guard.rs"), "{message}");
        assert_eq!(catch(|| 3), Ok(3));
    }
}
