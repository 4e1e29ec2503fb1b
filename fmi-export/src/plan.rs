//! Access plans: a checked array of value references together with where each of its values
//! is read from or written to.
//!
//! A co-simulation master passes the same array to `fmi2GetReal` at every communication
//! step. An instance keeps the plan of the last array read, so a repeated array costs one
//! comparison instead of a checked table lookup per value reference before the values are
//! read. A plan depends only on the array, the base type asked for and the model's static
//! variable table, never on the instance's state: a kept plan cannot go stale, and every
//! value reference of an array is checked before the first call with it reads anything.
//! Writes make no plan: they check every value anyway (finite, settable in this state), and
//! the table lookup alongside costs no more than comparing the array would (measured with
//! callgrind).

use super::failure::CallResult;
use super::variables::{Access, BaseType, VariableSpec};

/// Where the value at one position of an array comes from or goes to.
pub enum Source<O: 'static> {
    /// Input number `j`.
    Input(usize),
    /// An output, read from the model's outputs with this function.
    Output(fn(&O) -> f64),
    /// A parameter: the variable with this value reference.
    Parameter(u32),
}

// A derive would require `O: Clone`; a `Source` holds only a number or a fn pointer.
impl<O> Clone for Source<O> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<O> Copy for Source<O> {}

/// A checked array of value references of one base type and the source of each value.
pub struct Plan<O: 'static> {
    want: BaseType,
    vrs: Vec<u32>,
    sources: Vec<Source<O>>,
    /// Whether the array has outputs, and if so whether one of them has direct feedthrough.
    outputs: Option<bool>,
}

impl<O> Default for Plan<O> {
    /// The plan of an empty array of Reals.
    fn default() -> Self {
        Self {
            want: BaseType::Real,
            vrs: Vec::new(),
            sources: Vec::new(),
            outputs: None,
        }
    }
}

impl<O> Plan<O> {
    /// Makes this the plan of `vrs` (of base type `want`), looking each value reference up
    /// with `lookup` unless it already is. On a failed lookup the plan becomes that of the
    /// empty array.
    #[inline]
    pub fn prepare<P: 'static>(
        &mut self,
        want: BaseType,
        vrs: &[u32],
        lookup: impl Fn(u32) -> CallResult<&'static VariableSpec<P, O>>,
    ) -> CallResult {
        // Compared element by element: for the few references of a step this is cheaper
        // than the call to memcmp that slice equality makes.
        if self.want == want
            && self.vrs.len() == vrs.len()
            && self.vrs.iter().zip(vrs).all(|(a, b)| a == b)
        {
            return Ok(());
        }
        self.rebuild(want, vrs, lookup)
    }

    #[inline(never)]
    fn rebuild<P: 'static>(
        &mut self,
        want: BaseType,
        vrs: &[u32],
        lookup: impl Fn(u32) -> CallResult<&'static VariableSpec<P, O>>,
    ) -> CallResult {
        self.want = want;
        self.vrs.clear();
        self.sources.clear();
        self.outputs = None;
        for &vr in vrs {
            let spec = match lookup(vr) {
                Ok(spec) => spec,
                Err(failure) => {
                    self.sources.clear();
                    self.outputs = None;
                    return Err(failure);
                }
            };
            self.sources.push(match spec.access {
                Access::Input(j) => Source::Input(j),
                Access::Output {
                    get, feedthrough, ..
                } => {
                    self.outputs = Some(self.outputs == Some(true) || feedthrough);
                    Source::Output(get)
                }
                _ => Source::Parameter(vr),
            });
        }
        self.vrs.extend_from_slice(vrs);
        Ok(())
    }

    /// The source of each value, in the order of the array.
    pub fn sources(&self) -> &[Source<O>] {
        &self.sources
    }

    /// `None` if the array has no outputs; otherwise whether one of them has direct
    /// feedthrough.
    pub fn outputs(&self) -> Option<bool> {
        self.outputs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::failure::Failure;
    use crate::variables::InitialDependency;
    use std::cell::Cell;

    struct Outputs(f64);

    static TABLE: [VariableSpec<f64, Outputs>; 3] = [
        VariableSpec {
            name: "u",
            description: "",
            unit: None,
            access: Access::Input(0),
        },
        VariableSpec {
            name: "y",
            description: "",
            unit: None,
            access: Access::Output {
                get: |o| o.0,
                feedthrough: true,
                initial: InitialDependency::Everything,
            },
        },
        VariableSpec {
            name: "p",
            description: "",
            unit: None,
            access: Access::Real {
                get: |p| *p,
                set: |p, v| *p = v,
            },
        },
    ];

    /// A lookup of `TABLE` that counts its calls.
    fn counting(
        calls: &Cell<usize>,
    ) -> impl Fn(u32) -> CallResult<&'static VariableSpec<f64, Outputs>> + '_ {
        move |vr| {
            calls.set(calls.get() + 1);
            TABLE
                .get(vr as usize)
                .ok_or_else(|| Failure::error(format!("unknown {vr}")))
        }
    }

    fn kinds(plan: &Plan<Outputs>) -> Vec<&'static str> {
        plan.sources()
            .iter()
            .map(|s| match s {
                Source::Input(_) => "input",
                Source::Output(_) => "output",
                Source::Parameter(_) => "parameter",
            })
            .collect()
    }

    #[test]
    fn a_repeated_array_is_looked_up_once_and_a_changed_one_again() {
        let calls = Cell::new(0);
        let mut plan = Plan::default();
        plan.prepare(BaseType::Real, &[2, 1, 0], counting(&calls))
            .unwrap();
        assert_eq!(calls.get(), 3);
        assert_eq!(kinds(&plan), ["parameter", "output", "input"]);
        assert_eq!(plan.outputs(), Some(true));
        plan.prepare(BaseType::Real, &[2, 1, 0], counting(&calls))
            .unwrap();
        assert_eq!(calls.get(), 3, "the same array is not looked up again");
        plan.prepare(BaseType::Real, &[2, 0], counting(&calls))
            .unwrap();
        assert_eq!(calls.get(), 5);
        assert_eq!(kinds(&plan), ["parameter", "input"]);
        assert_eq!(plan.outputs(), None);
        plan.prepare(BaseType::Integer, &[2, 0], counting(&calls))
            .unwrap();
        assert_eq!(calls.get(), 7, "another base type is a new plan");
    }

    #[test]
    fn a_failed_lookup_leaves_the_plan_of_the_empty_array() {
        let calls = Cell::new(0);
        let mut plan = Plan::default();
        plan.prepare(BaseType::Real, &[1], counting(&calls))
            .unwrap();
        assert!(plan
            .prepare(BaseType::Real, &[0, 7], counting(&calls))
            .is_err());
        assert!(plan.sources().is_empty());
        assert_eq!(plan.outputs(), None);
        // The same bad array is looked up (and refused) again, not taken as prepared.
        assert!(plan
            .prepare(BaseType::Real, &[0, 7], counting(&calls))
            .is_err());
        assert_eq!(calls.get(), 5);
        plan.prepare(BaseType::Boolean, &[], counting(&calls))
            .unwrap();
        assert!(plan.sources().is_empty());
    }
}
