//! A fill-reducing ordering for the Newton systems: nested dissection of the Delaunay graph,
//! with separators found from the centres' positions.
//!
//! The graph of the Laguerre Delaunay edges is planar (it lives on the sphere) and its edges
//! join cells that touch, so a plane cuts it along a short separator: the cells on one side
//! that have a neighbour on the other. Ordering each side recursively before its separator
//! gives a Cholesky factor with about `n log n` entries, like minimum degree on such graphs,
//! at a small fraction of its cost; and unlike a kept minimum-degree ordering it stays good
//! however many edges flip between Newton steps, because it is recomputed from the current
//! graph every step in `O(n log n)`.

/// Parts of at most this many nodes are not split further.
const LEAF: usize = 8;

/// The ordering `(forward, inverse)` of nodes `0..m` (`forward[k]` is the node eliminated
/// `k`-th) for the graph of `edges` `(i, j)` among `m` nodes (edges to nodes `>= m` are
/// ignored), each node placed at `points[node]`.
pub(crate) fn nested_dissection(
    m: usize,
    edges: impl Iterator<Item = (usize, usize)> + Clone,
    points: &[[f64; 3]],
) -> (Vec<usize>, Vec<usize>) {
    // Adjacency in compressed rows, both directions.
    let mut start = vec![0usize; m + 1];
    for (i, j) in edges.clone().filter(|&(i, j)| i < m && j < m) {
        start[i + 1] += 1;
        start[j + 1] += 1;
    }
    for k in 0..m {
        start[k + 1] += start[k];
    }
    let mut next = start.clone();
    let mut adjacent = vec![0usize; start[m]];
    for (i, j) in edges.filter(|&(i, j)| i < m && j < m) {
        adjacent[next[i]] = j;
        next[i] += 1;
        adjacent[next[j]] = i;
        next[j] += 1;
    }
    let graph = Graph {
        start,
        adjacent,
        points,
    };
    // `part[v]` names the part v is in while it is being split; `SEPARATED` once v is placed
    // in a separator.
    let mut part = vec![0usize; m];
    let mut nodes: Vec<usize> = (0..m).collect();
    let mut forward = Vec::with_capacity(m);
    let mut fresh = 1;
    graph.dissect(&mut nodes, 0, &mut part, &mut fresh, &mut forward);
    let mut inverse = vec![0usize; m];
    for (k, &v) in forward.iter().enumerate() {
        inverse[v] = k;
    }
    (forward, inverse)
}

struct Graph<'a> {
    start: Vec<usize>,
    adjacent: Vec<usize>,
    points: &'a [[f64; 3]],
}

impl Graph<'_> {
    /// Append to `order` the nodes of part `id` (`nodes`): the two halves of a split along
    /// the widest coordinate, each recursively, then the separator between them.
    fn dissect(
        &self,
        nodes: &mut [usize],
        id: usize,
        part: &mut [usize],
        fresh: &mut usize,
        order: &mut Vec<usize>,
    ) {
        if nodes.len() <= LEAF {
            order.extend_from_slice(nodes);
            return;
        }
        let mut low = [f64::INFINITY; 3];
        let mut high = [f64::NEG_INFINITY; 3];
        for &v in nodes.iter() {
            for k in 0..3 {
                low[k] = low[k].min(self.points[v][k]);
                high[k] = high[k].max(self.points[v][k]);
            }
        }
        let axis = (0..3)
            .max_by(|&a, &b| (high[a] - low[a]).total_cmp(&(high[b] - low[b])))
            .unwrap_or(0);
        let half = nodes.len() / 2;
        nodes.select_nth_unstable_by(half, |&a, &b| {
            self.points[a][axis].total_cmp(&self.points[b][axis])
        });
        let (left_id, right_id) = (*fresh, *fresh + 1);
        *fresh += 2;
        let (left, right) = nodes.split_at_mut(half);
        left.iter().for_each(|&v| part[v] = left_id);
        right.iter().for_each(|&v| part[v] = right_id);
        // The separator: the left nodes with a neighbour on the right.
        let mut separator = Vec::new();
        let mut kept = 0;
        for k in 0..left.len() {
            let v = left[k];
            let neighbours = &self.adjacent[self.start[v]..self.start[v + 1]];
            if neighbours.iter().any(|&u| part[u] == right_id) {
                separator.push(v);
            } else {
                left[kept] = v;
                kept += 1;
            }
        }
        // Separator nodes leave the left part (they are ordered last).
        separator.iter().for_each(|&v| part[v] = id);
        self.dissect(&mut left[..kept], left_id, part, fresh, order);
        self.dissect(right, right_id, part, fresh, order);
        order.extend_from_slice(&separator);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::perm::PermRef;
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
    use faer::sparse::SymbolicSparseColMatRef;
    use faer::Side;

    #[test]
    fn a_grid_is_ordered_as_a_permutation_with_separators_last() {
        // A 40 x 40 grid in the plane z = 0: the first cut is a column of 40 nodes.
        let side = 40;
        let points: Vec<[f64; 3]> = (0..side * side)
            .map(|k| [(k % side) as f64, (k / side) as f64 * 0.999, 0.0])
            .collect();
        let mut edges = Vec::new();
        for k in 0..side * side {
            if k % side + 1 < side {
                edges.push((k, k + 1));
            }
            if k + side < side * side {
                edges.push((k, k + side));
            }
        }
        let (forward, inverse) = nested_dissection(side * side, edges.iter().copied(), &points);
        let mut seen = vec![false; side * side];
        for (k, &v) in forward.iter().enumerate() {
            assert!(!seen[v]);
            seen[v] = true;
            assert_eq!(inverse[v], k);
        }
        // The last `side` nodes eliminated are the first separator: one column of the grid.
        let last: Vec<usize> = forward[side * side - side..].to_vec();
        assert!(last.iter().all(|&v| v % side == last[0] % side));
        // Less fill than the natural (row by row) order, whose factor is banded, and about as
        // little as minimum degree.
        let m = side * side;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for k in 0..m {
            row_idx.push(k);
            row_idx.extend(edges.iter().filter(|e| e.0 == k).map(|e| e.1));
            col_ptr.push(row_idx.len());
        }
        let structure = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &row_idx);
        let fill = |ordering| {
            factorize_symbolic_cholesky(structure, Side::Lower, ordering, Default::default())
                .unwrap()
                .len_val()
        };
        let perm = PermRef::new_checked(&forward, &inverse, m);
        let dissected = fill(SymmetricOrdering::Custom(perm));
        let identity: Vec<usize> = (0..m).collect();
        let natural = fill(SymmetricOrdering::Custom(PermRef::new_checked(
            &identity, &identity, m,
        )));
        let minimum_degree = fill(SymmetricOrdering::Amd);
        assert!(
            dissected < natural && dissected * 2 < minimum_degree * 3,
            "{dissected} vs natural {natural}, minimum degree {minimum_degree}"
        );
    }
}
