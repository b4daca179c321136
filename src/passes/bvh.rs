//! A bounding volume hierarchy over boxes, built in f64 at compile time by
//! the surface area heuristic, and laid out for stackless traversal.
//!
//! A leaf holds one to [`LEAF_MAX`] boxes: the heuristic keeps a few
//! together where testing them all costs less than the two box tests a
//! split adds (see [`LEAF_TEST_COST`]).
//!
//! Nodes are stored depth first, so a node's first child is the next node;
//! each node also keeps the index just past its subtree (`miss`). A ray that
//! enters a node's box goes on to the next node, one that misses it jumps to
//! `miss` (Smits, "Efficiency issues for ray tracing", 1998). Traversal then
//! needs no stack, and every node is visited at most once per ray, which
//! bounds the loop iterations a ray costs by the node count and the leaves'
//! boxes, each tested once (the shader's walk takes one step per node and
//! one per object of a leaf it enters). The order is
//! fixed, so the builder puts the child nearer a viewpoint first (the eye:
//! primary rays, most of the walks, then meet near boxes first, and their
//! nearest hit culls the boxes behind it sooner).

use super::Aabb;

/// One node of the hierarchy.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Node {
    /// A box containing every box below this node.
    pub bounds: Aabb,
    /// The index of the node after this one's subtree: where a ray goes
    /// when it misses `bounds` (the node count for the last subtree).
    pub miss: usize,
    /// For a leaf, the indices of its boxes in the builder's input; empty
    /// for an inner node, whose two children are the next node and its
    /// sibling.
    pub items: Vec<usize>,
}

impl Node {
    /// Whether the node is a leaf.
    pub fn is_leaf(&self) -> bool {
        !self.items.is_empty()
    }
}

/// The most boxes one leaf holds.
pub const LEAF_MAX: usize = 4;

/// What testing one item of a leaf costs, in box tests. A leaf of n items
/// costs n of these; splitting it costs the two children's box tests plus
/// each child's items weighted by the chance (area ratio) that a ray
/// through the parent enters it. The shader reads two table rows for a box
/// and two for a sphere (its header and its record), and lavapipe's cost
/// is the reads, so one box test is about one object test.
pub const LEAF_TEST_COST: f64 = 1.0;

/// Builds the hierarchy over `boxes`, each inner node's child nearer
/// `viewpoint` first; empty input gives no nodes.
///
/// ```
/// use quadray::passes::{Aabb, bvh};
/// let unit = |x: f64| Aabb { min: [x, 0.0, 0.0], max: [x + 1.0, 1.0, 1.0] };
/// // Two boxes far apart from a third: the near pair shares a leaf.
/// let nodes = bvh::build(&[unit(0.0), unit(100.0), unit(2.0)], [0.0; 3]);
/// assert_eq!(nodes.len(), 3); // the root, then the leaves [0, 2] and [1]
/// assert_eq!(nodes[0].miss, 3);
/// assert_eq!(nodes[0].bounds.max[0], 101.0);
/// assert_eq!(nodes[1].items, vec![0, 2]);
/// ```
pub fn build(boxes: &[Aabb], viewpoint: [f64; 3]) -> Vec<Node> {
    let mut nodes = Vec::with_capacity(boxes.len().saturating_mul(2));
    let mut items: Vec<usize> = (0..boxes.len()).collect();
    if !items.is_empty() {
        split(boxes, &mut items, viewpoint, &mut nodes);
    }
    nodes
}

/// Emits the subtree over `items` at the end of `nodes`.
fn split(boxes: &[Aabb], items: &mut [usize], viewpoint: [f64; 3], nodes: &mut Vec<Node>) {
    let at = nodes.len();
    let bounds = union(items.iter().map(|&i| boxes[i]));
    nodes.push(Node { bounds, miss: 0, items: Vec::new() });
    let (cut, cost) = if items.len() > 1 { best_cut(boxes, items) } else { (0, f64::INFINITY) };
    // A split costs two box tests and, per child, its items' tests times
    // the chance a ray through this box enters the child's.
    let split_cost = 2.0 + LEAF_TEST_COST * cost / area(&bounds).max(f64::MIN_POSITIVE);
    let leaf_cost = LEAF_TEST_COST * items.len() as f64;
    if items.len() == 1 || (items.len() <= LEAF_MAX && leaf_cost <= split_cost) {
        items.sort_by(|&a, &b| {
            distance_sq(&boxes[a], viewpoint).total_cmp(&distance_sq(&boxes[b], viewpoint)).then(a.cmp(&b))
        });
        nodes[at].items = items.to_vec();
    } else {
        let (left, right) = items.split_at_mut(cut);
        let distance = |part: &[usize]| distance_sq(&union(part.iter().map(|&i| boxes[i])), viewpoint);
        if distance(right) < distance(left) {
            split(boxes, right, viewpoint, nodes);
            split(boxes, left, viewpoint, nodes);
        } else {
            split(boxes, left, viewpoint, nodes);
            split(boxes, right, viewpoint, nodes);
        }
    }
    nodes[at].miss = nodes.len();
}

/// The squared distance from `p` to the box (0 inside it).
fn distance_sq(b: &Aabb, p: [f64; 3]) -> f64 {
    (0..3).map(|i| (b.min[i] - p[i]).max(p[i] - b.max[i]).max(0.0).powi(2)).sum()
}

/// Sorts `items` along the best axis and returns where to cut them, and
/// that cut's cost: the least area(left)·|left| + area(right)·|right|.
fn best_cut(boxes: &[Aabb], items: &mut [usize]) -> (usize, f64) {
    let centre = |i: usize, axis: usize| boxes[i].min[axis] + boxes[i].max[axis];
    let mut best = (f64::INFINITY, 0, items.len() / 2);
    for axis in 0..3 {
        items.sort_by(|&a, &b| centre(a, axis).total_cmp(&centre(b, axis)).then(a.cmp(&b)));
        let n = items.len();
        // Area of the boxes after the cut, for every cut from the right.
        let mut right = vec![0.0; n];
        let mut acc: Option<Aabb> = None;
        for k in (1..n).rev() {
            let b = boxes[items[k]];
            acc = Some(acc.map_or(b, |a| union([a, b])));
            right[k] = area(&acc.unwrap_or(b));
        }
        let mut left: Option<Aabb> = None;
        for k in 1..n {
            let b = boxes[items[k - 1]];
            left = Some(left.map_or(b, |a| union([a, b])));
            let cost = area(&left.unwrap_or(b)) * k as f64 + right[k] * (n - k) as f64;
            if cost < best.0 {
                best = (cost, axis, k);
            }
        }
    }
    let axis = best.1;
    items.sort_by(|&a, &b| centre(a, axis).total_cmp(&centre(b, axis)).then(a.cmp(&b)));
    (best.2, best.0)
}

fn union(boxes: impl IntoIterator<Item = Aabb>) -> Aabb {
    let mut out = Aabb { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };
    for b in boxes {
        for i in 0..3 {
            out.min[i] = out.min[i].min(b.min[i]);
            out.max[i] = out.max[i].max(b.max[i]);
        }
    }
    out
}

/// Half the surface area, which the heuristic only compares.
fn area(b: &Aabb) -> f64 {
    let e = [b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]];
    e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(x: f64, y: f64, z: f64) -> Aabb {
        Aabb { min: [x, y, z], max: [x + 1.0, y + 1.0, z + 1.0] }
    }

    /// Walks the layout as the shader does, collecting the leaves whose
    /// boxes contain `point`.
    fn leaves_at(nodes: &[Node], boxes: &[Aabb], point: [f64; 3]) -> Vec<usize> {
        let inside = |b: &Aabb| (0..3).all(|i| b.min[i] <= point[i] && point[i] <= b.max[i]);
        let mut found = Vec::new();
        let mut i = 0;
        while i < nodes.len() {
            let node = &nodes[i];
            if !inside(&node.bounds) {
                i = node.miss;
                continue;
            }
            found.extend(node.items.iter().copied().filter(|&item| inside(&boxes[item])));
            i += 1;
        }
        found.sort();
        found
    }

    #[test]
    fn every_box_is_one_leaf_and_the_walk_finds_exactly_the_boxes_at_a_point() {
        // A 5×4×3 grid of unit cubes two apart, and one large box over part of it.
        let mut boxes = Vec::new();
        for x in 0..5 {
            for y in 0..4 {
                for z in 0..3 {
                    boxes.push(cube(2.0 * x as f64, 2.0 * y as f64, 2.0 * z as f64));
                }
            }
        }
        boxes.push(Aabb { min: [0.0, 0.0, 0.0], max: [3.5, 3.5, 0.5] });
        let nodes = build(&boxes, [100.0, 100.0, 100.0]);
        assert!(nodes.len() < 2 * boxes.len());
        assert!(nodes.iter().all(|n| n.items.len() <= LEAF_MAX));
        let mut items: Vec<usize> = nodes.iter().flat_map(|n| n.items.iter().copied()).collect();
        items.sort();
        assert_eq!(items, (0..boxes.len()).collect::<Vec<_>>());
        assert_eq!(leaves_at(&nodes, &boxes, [4.5, 6.5, 2.5]), vec![2 * 12 + 3 * 3 + 1]);
        assert_eq!(leaves_at(&nodes, &boxes, [0.25, 0.25, 0.25]), vec![0, 60]);
        assert_eq!(leaves_at(&nodes, &boxes, [3.25, 3.25, 0.25]), vec![60]);
        assert_eq!(leaves_at(&nodes, &boxes, [1.5, 0.5, 0.75]), Vec::<usize>::new());
        // Every inner node's box contains its first child's.
        for (i, node) in nodes.iter().enumerate() {
            if !node.is_leaf() {
                let child = &nodes[i + 1];
                assert!((0..3).all(|a| node.bounds.min[a] <= child.bounds.min[a]
                    && child.bounds.max[a] <= node.bounds.max[a]));
            }
        }
    }

    #[test]
    fn the_heuristic_splits_two_clusters_apart() {
        let boxes = [cube(0.0, 0.0, 0.0), cube(100.0, 0.0, 0.0), cube(1.0, 0.0, 0.0), cube(101.0, 0.0, 0.0)];
        let nodes = build(&boxes, [-5.0, 0.0, 0.0]);
        // Root, then the near cluster's leaf, then the far one's: a pair
        // costs two tests as a leaf and more split.
        assert_eq!(nodes.len(), 3);
        assert_eq!(nodes[1].bounds.max[0], 2.0);
        assert_eq!(nodes[1].miss, 2);
        assert_eq!(nodes[1].items, vec![0, 2]);
        assert_eq!(nodes[2].bounds.min[0], 100.0);
        // Seen from the other side, the other cluster comes first, and the
        // nearer box first in each leaf.
        let nodes = build(&boxes, [200.0, 0.0, 0.0]);
        assert_eq!(nodes[1].items, vec![3, 1]);
        assert_eq!(nodes[2].items, vec![2, 0]);
        assert!(build(&[], [0.0; 3]).is_empty());
        assert_eq!(build(&[cube(0.0, 0.0, 0.0)], [0.0; 3])[0].items, vec![0]);
    }
}
