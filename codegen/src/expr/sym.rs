//! [`Sym`]: a symbolic scalar that records into a thread-local [`Graph`].
//!
//! Running a runtime algorithm written over `Scalar` with `Sym` builds the
//! expression graph of its result. A [`Recording`] installs a fresh graph on
//! the current thread and hands it back when finished.

use std::cell::RefCell;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use spacearm_core::Scalar;

use super::graph::{Graph, Id};

thread_local! {
    static GRAPH: RefCell<Option<Graph>> = const { RefCell::new(None) };
}

fn with<R>(f: impl FnOnce(&mut Graph) -> R) -> R {
    GRAPH.with(|g| f(g.borrow_mut().as_mut().expect("Sym used outside a Recording")))
}

/// A node of the graph being recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sym(pub Id);

/// Records every [`Sym`] operation on this thread until [`Recording::finish`].
pub struct Recording(());

impl Recording {
    /// Starts recording into an empty graph.
    ///
    /// # Panics
    /// If a recording is already active on this thread.
    pub fn start() -> Self {
        GRAPH.with(|g| {
            let mut g = g.borrow_mut();
            assert!(g.is_none(), "a Recording is already active");
            *g = Some(Graph::new());
        });
        Recording(())
    }

    /// Input variable `k`.
    pub fn var(&self, k: u32) -> Sym {
        Sym(with(|g| g.var(k)))
    }

    /// Runs `f` on the graph (e.g. to differentiate it).
    pub fn with_graph<R>(&self, f: impl FnOnce(&mut Graph) -> R) -> R {
        with(f)
    }

    /// Ends the recording and returns the graph.
    pub fn finish(self) -> Graph {
        GRAPH.with(|g| g.borrow_mut().take().expect("recording active"))
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        GRAPH.with(|g| g.borrow_mut().take());
    }
}

macro_rules! binary {
    ($tr:ident, $method:ident, $graph:ident) => {
        impl $tr for Sym {
            type Output = Sym;
            fn $method(self, rhs: Sym) -> Sym {
                Sym(with(|g| g.$graph(self.0, rhs.0)))
            }
        }
    };
}

binary!(Add, add, add);
binary!(Sub, sub, sub);
binary!(Mul, mul, mul);
binary!(Div, div, div);

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym(with(|g| g.neg(self.0)))
    }
}

impl AddAssign for Sym {
    fn add_assign(&mut self, rhs: Sym) {
        *self = *self + rhs;
    }
}

impl Scalar for Sym {
    fn constant(value: f64) -> Self {
        Sym(with(|g| g.constant(value)))
    }

    fn sin_cos(self) -> (Self, Self) {
        with(|g| (Sym(g.sin(self.0)), Sym(g.cos(self.0))))
    }
}
