//! Wall time per phase of a training step (`partialbigrasp-train bench
//! --profile`). Off unless [`enable`]d, so the training loop pays one atomic
//! load per phase. burn's `flex` backend runs every op eagerly, so the time
//! around a call is the time of its ops.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

static ON: AtomicBool = AtomicBool::new(false);

thread_local! {
    static ACC: RefCell<Vec<(&'static str, f64)>> = const { RefCell::new(Vec::new()) };
}

/// Switches the profiler on or off and clears what it gathered.
pub fn enable(on: bool) {
    ON.store(on, Ordering::SeqCst);
    ACC.with(|a| a.borrow_mut().clear());
}

fn add(name: &'static str, dt: f64) {
    ACC.with(|a| {
        let mut a = a.borrow_mut();
        match a.iter_mut().find(|(n, _)| *n == name) {
            Some(e) => e.1 += dt,
            None => a.push((name, dt)),
        }
    });
}

/// Runs `f`, adding its wall time to phase `name` when the profiler is on.
pub fn phase<T>(name: &'static str, f: impl FnOnce() -> T) -> T {
    if !ON.load(Ordering::Relaxed) {
        return f();
    }
    let t = Instant::now();
    let r = f();
    add(name, t.elapsed().as_secs_f64());
    r
}

/// Times the rest of a scope (until dropped) as phase `name`.
pub struct Scope(&'static str, Option<Instant>);

impl Scope {
    /// Starts timing when the profiler is on.
    pub fn new(name: &'static str) -> Self {
        Self(name, ON.load(Ordering::Relaxed).then(Instant::now))
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        if let Some(t) = self.1 {
            add(self.0, t.elapsed().as_secs_f64());
        }
    }
}

/// The phases gathered so far, in first-seen order (seconds).
pub fn take() -> Vec<(&'static str, f64)> {
    ACC.with(|a| std::mem::take(&mut *a.borrow_mut()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn phases_add_up_by_name_only_when_enabled() {
        super::enable(false);
        assert_eq!(super::phase("a", || 3), 3);
        assert!(super::take().is_empty());
        super::enable(true);
        for _ in 0..2 {
            super::phase("a", || std::thread::sleep(std::time::Duration::from_millis(2)));
        }
        super::phase("b", || ());
        let p = super::take();
        super::enable(false);
        assert_eq!(p.iter().map(|x| x.0).collect::<Vec<_>>(), ["a", "b"]);
        assert!(p[0].1 >= 0.004, "{p:?}");
    }
}
