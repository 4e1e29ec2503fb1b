//! The order of the components in a Gauss-Seidel step, and each component's sub-steps.

use super::*;

impl<'s> Builder<'s> {
    /// The Gauss-Seidel evaluation order: nodes are the outputs (`0..n`) and the links
    /// (`n..`); a link follows its source output, and an output follows every link into an
    /// input it depends on (ModelStructure/Outputs: no `dependencies` attribute means all
    /// inputs, an empty one none).
    pub(super) fn order(&self) -> Result<Vec<Node>, PlanError> {
        let n = self.outputs.len();
        let mut graph = Graph::new(n + self.links.len());
        for (l, link) in self.links.iter().enumerate() {
            graph.add_edge(link.from, n + l);
            let md = self.md(link.component);
            let input_index = md.variable_index(&link.input).expect("resolved input");
            for (o, output) in self.outputs.iter().enumerate() {
                if output.component != link.component {
                    continue;
                }
                let index = md.variable_index(&output.variable).expect("listed output");
                let unknown = md.model_structure.outputs.iter().find(|u| u.index == index);
                let depends = match unknown.and_then(|u| u.dependencies.as_ref()) {
                    Some(dependencies) => dependencies.contains(&input_index),
                    None => true,
                };
                if depends {
                    graph.add_edge(n + l, o);
                }
            }
        }
        let node = |i: usize| {
            if i < n {
                Node::Output(i)
            } else {
                Node::Link(i - n)
            }
        };
        match graph.topological_order() {
            Ok(order) => Ok(order.into_iter().map(node).collect()),
            Err(cycle) => Err(PlanError::AlgebraicLoop {
                cycle: cycle
                    .into_iter()
                    .map(|i| match node(i) {
                        Node::Output(o) => {
                            let out = &self.outputs[o];
                            format!("{}.{}", self.component(out.component).name, out.variable)
                        }
                        Node::Link(l) => {
                            let link = &self.links[l];
                            format!("{}.{}", self.component(link.component).name, link.input)
                        }
                    })
                    .collect(),
            }),
        }
    }
}

/// The sub-steps of each component: h / h_c for its step h_c (an option, else its
/// `ComponentStep` annotation), which must be a whole number.
pub(super) fn substeps(
    structure: &SystemStructure,
    options: &PlanOptions,
) -> Result<Vec<usize>, PlanError> {
    let components = &structure.system.components;
    for (name, _) in &options.component_steps {
        if !components.iter().any(|c| &c.name == name) {
            return Err(PlanError::ComponentStep {
                component: name.clone(),
                problem: format!(
                    "no such component in system '{}' (components: {})",
                    structure.system.name,
                    list(components.iter().map(|c| &c.name))
                ),
            });
        }
    }
    components
        .iter()
        .map(|c| {
            let chosen = options
                .component_steps
                .iter()
                .rev()
                .find(|(name, _)| *name == c.name)
                .map(|(_, h)| *h)
                .or(c.step_size);
            let Some(h_c) = chosen else {
                return Ok(1);
            };
            let problem = |problem: String| PlanError::ComponentStep {
                component: c.name.clone(),
                problem,
            };
            let h = options.step;
            if !(h_c.is_finite() && h_c > 0.0) {
                return Err(problem(format!("its step {h_c} is not a positive number")));
            }
            if h_c > h * (1.0 + 1e-9) {
                return Err(problem(format!(
                    "its step {h_c} is larger than the system step {h}"
                )));
            }
            let ratio = h / h_c;
            let n = ratio.round();
            if (n * h_c - h).abs() > 1e-9 * h {
                return Err(problem(format!(
                    "its step {h_c} does not divide the system step {h} (ratio {ratio}); it must be h/N for a whole N"
                )));
            }
            Ok(n as usize)
        })
        .collect()
}
