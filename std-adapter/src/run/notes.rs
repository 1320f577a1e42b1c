//! Where a run's warnings and notes go: to stderr, or, while a caller
//! collects them ([`collecting`]: Python's `aerate.run`, which issues them
//! through Python's `warnings`), to that caller. The header and the summary
//! of a run that is not quiet always go to stderr.

use std::cell::RefCell;

thread_local! {
    /// The lines a caller on this thread collects, if one does.
    static COLLECTED: RefCell<Option<Vec<String>>> = const { RefCell::new(None) };
}

/// One line of a warning, a note or a hint: collected, or written to stderr.
pub(crate) fn line(text: String) {
    COLLECTED.with(|c| match c.borrow_mut().as_mut() {
        Some(lines) => lines.push(text),
        None => eprintln!("{text}"),
    });
}

/// Runs `f` with the warnings, notes and hints it says on this thread
/// collected instead of written; returns them, a line each (a hint's line
/// starts `  hint:`).
pub fn collecting<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    let before = COLLECTED.with(|c| c.borrow_mut().replace(Vec::new()));
    let out = f();
    let lines = COLLECTED.with(|c| std::mem::replace(&mut *c.borrow_mut(), before));
    (out, lines.unwrap_or_default())
}

/// `eprintln!` for a warning, a note or a hint ([`line`]).
macro_rules! say {
    ($($t:tt)*) => {
        $crate::run::notes::line(format!($($t)*))
    };
}
pub(crate) use say;
