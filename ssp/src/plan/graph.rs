//! A small directed graph: a deterministic topological order, or a cycle when there is none.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A directed graph on the nodes `0..n`.
#[derive(Debug, Clone)]
pub(super) struct Graph {
    successors: Vec<Vec<usize>>,
    predecessors: Vec<Vec<usize>>,
}

impl Graph {
    /// A graph with `n` nodes and no edges.
    pub(super) fn new(n: usize) -> Self {
        Self {
            successors: vec![Vec::new(); n],
            predecessors: vec![Vec::new(); n],
        }
    }

    /// Adds the edge `from → to`.
    pub(super) fn add_edge(&mut self, from: usize, to: usize) {
        self.successors[from].push(to);
        self.predecessors[to].push(from);
    }

    /// All nodes with every edge going forward (Kahn's algorithm, always taking the smallest
    /// ready node), or, if the graph has a cycle, one cycle: its nodes in edge order starting
    /// at its smallest node, that node repeated at the end.
    pub(super) fn topological_order(&self) -> Result<Vec<usize>, Vec<usize>> {
        let n = self.successors.len();
        let mut waiting: Vec<usize> = self.predecessors.iter().map(Vec::len).collect();
        let mut ready: BinaryHeap<Reverse<usize>> =
            (0..n).filter(|&v| waiting[v] == 0).map(Reverse).collect();
        let mut order = Vec::with_capacity(n);
        while let Some(Reverse(v)) = ready.pop() {
            order.push(v);
            for &w in &self.successors[v] {
                waiting[w] -= 1;
                if waiting[w] == 0 {
                    ready.push(Reverse(w));
                }
            }
        }
        if order.len() == n {
            return Ok(order);
        }
        // Every node left waits for another node left: walking back along such predecessors
        // must revisit a node, and the walk between the two visits is a cycle.
        let left = |v: usize| waiting[v] > 0;
        let start = (0..n).find(|&v| left(v)).expect("some node is left");
        let mut walk = vec![start];
        let mut seen = vec![usize::MAX; n];
        seen[start] = 0;
        loop {
            let v = *walk.last().expect("walk is not empty");
            let p = *self.predecessors[v]
                .iter()
                .find(|&&p| left(p))
                .expect("a node left has a predecessor left");
            if seen[p] != usize::MAX {
                let mut cycle: Vec<usize> = walk[seen[p]..].to_vec();
                cycle.reverse();
                let smallest = (0..cycle.len())
                    .min_by_key(|&i| cycle[i])
                    .expect("non-empty");
                cycle.rotate_left(smallest);
                cycle.push(cycle[0]);
                return Err(cycle);
            }
            seen[p] = walk.len();
            walk.push(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(n: usize, edges: &[(usize, usize)]) -> Graph {
        let mut g = Graph::new(n);
        for &(a, b) in edges {
            g.add_edge(a, b);
        }
        g
    }

    #[test]
    fn orders_respect_every_edge_and_prefer_small_nodes() {
        let g = graph(5, &[(3, 1), (1, 0), (4, 2)]);
        let order = g.topological_order().unwrap();
        assert_eq!(order, vec![3, 1, 0, 4, 2]);
        assert_eq!(graph(3, &[]).topological_order().unwrap(), vec![0, 1, 2]);
    }

    #[test]
    fn a_cycle_is_returned_in_edge_order_from_its_smallest_node() {
        // 0 -> 1 -> 2 -> 3 -> 1 and 3 -> 4: the cycle is 1 -> 2 -> 3 -> 1.
        let g = graph(5, &[(0, 1), (1, 2), (2, 3), (3, 1), (3, 4)]);
        assert_eq!(g.topological_order().unwrap_err(), vec![1, 2, 3, 1]);
        assert_eq!(
            graph(2, &[(1, 1)]).topological_order().unwrap_err(),
            vec![1, 1]
        );
        let two = graph(4, &[(3, 2), (2, 3), (0, 1)]);
        assert_eq!(two.topological_order().unwrap_err(), vec![2, 3, 2]);
    }
}
