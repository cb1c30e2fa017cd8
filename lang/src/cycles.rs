//! The rules about cycles of the graph, once for the compiler and the runtime. A cycle that
//! passes no S-node (`if`) recurses forever, whatever the parameters: the compiler reports it at
//! a node's span, the runtime checks hand-built graphs with the same search. And an S-node's
//! *terminal branch*, where its recursion ends, is what level of detail takes for an instance
//! too small to see.

/// The first cycle of the graph whose nodes are all not S-nodes, as the node indices along it
/// (the first repeated at the end), or `None`. `edges(i)` are the children of node `i` that a
/// cycle may continue through: none for an S-node.
pub fn cycle_without_select(n: usize, edges: impl Fn(usize) -> Vec<usize>) -> Option<Vec<usize>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Active,
        Done,
    }
    let mut mark = vec![Mark::New; n];
    for start in 0..n {
        if mark[start] != Mark::New {
            continue;
        }
        let mut stack = vec![edges(start)];
        let mut path = vec![start];
        mark[start] = Mark::Active;
        while let Some(next) = stack.last_mut() {
            match next.pop() {
                Some(j) if mark[j] == Mark::Active => {
                    let from = path.iter().position(|&p| p == j).unwrap_or(0);
                    let mut cycle = path[from..].to_vec();
                    cycle.push(j);
                    return Some(cycle);
                }
                Some(j) if mark[j] == Mark::New => {
                    mark[j] = Mark::Active;
                    path.push(j);
                    stack.push(edges(j));
                }
                Some(_) => {}
                None => {
                    stack.pop();
                    if let Some(i) = path.pop() {
                        mark[i] = Mark::Done;
                    }
                }
            }
        }
    }
    None
}

/// Which branches of S-node `select` recurse: for each of its branch targets `targets` (in
/// source order, `else` last), whether a path leads from it back to `select`. `edges(i)` are
/// all children of node `i`, through S-nodes too.
pub fn recursing_branches(
    n: usize,
    edges: impl Fn(usize) -> Vec<usize>,
    select: usize,
    targets: &[usize],
) -> Vec<bool> {
    targets
        .iter()
        .map(|&t| reaches(n, &edges, t, select))
        .collect()
}

/// The terminal branch of S-node `select`, given which branches recurse
/// ([`recursing_branches`]): the first that does not, as an index into the branches; `None`
/// when every branch recurses. A Sierpinski's `if depth > 0 { … } else { sphere }` ends at
/// the sphere; where a recursion has two ends (`if depth == 0 { leaf } else if small { bud }
/// else { … }`), the first is taken.
pub fn terminal_branch(recursing: &[bool]) -> Option<usize> {
    recursing.iter().position(|r| !r)
}

/// Whether a path of zero or more edges leads from `from` to `to`.
fn reaches(n: usize, edges: &impl Fn(usize) -> Vec<usize>, from: usize, to: usize) -> bool {
    let mut seen = vec![false; n];
    let mut stack = vec![from];
    while let Some(i) = stack.pop() {
        if i == to {
            return true;
        }
        if i < n && !std::mem::replace(&mut seen[i], true) {
            stack.extend(edges(i));
        }
    }
    false
}

/// The strongly connected components of the graph (Tarjan's, without recursion): for each
/// node its component's number, numbered so that edges run from higher numbers to lower or
/// equal ones (a component comes after every component it reaches); and the count.
pub fn components(n: usize, edges: impl Fn(usize) -> Vec<usize>) -> (Vec<usize>, usize) {
    const NONE: usize = usize::MAX;
    let (mut index, mut low, mut comp) = (vec![NONE; n], vec![0; n], vec![NONE; n]);
    let (mut on_stack, mut stack) = (vec![false; n], vec![]);
    let (mut next, mut count) = (0, 0);
    for start in 0..n {
        if index[start] != NONE {
            continue;
        }
        // Each frame: a node and the children still to look at.
        let mut frames = vec![(start, edges(start))];
        index[start] = next;
        low[start] = next;
        next += 1;
        stack.push(start);
        on_stack[start] = true;
        while let Some((v, children)) = frames.last_mut() {
            let v = *v;
            if let Some(w) = children.pop() {
                if index[w] == NONE {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    frames.push((w, edges(w)));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if let Some((u, _)) = frames.last() {
                low[*u] = low[*u].min(low[v]);
            }
            if low[v] == index[v] {
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    comp[w] = count;
                    if w == v {
                        break;
                    }
                }
                count += 1;
            }
        }
    }
    (comp, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_terminal_branch_is_the_first_that_does_not_recurse() {
        // 0: if … { 1 } else if … { 2 } else { 3 }; 1 -> 0 recurses, 2 and 3 are leaves.
        let g = [vec![1, 2, 3], vec![0], vec![], vec![]];
        let e = |i: usize| g[i].clone();
        let r = recursing_branches(4, e, 0, &[1, 2, 3]);
        assert_eq!(r, [true, false, false]);
        assert_eq!(terminal_branch(&r), Some(1));
        assert_eq!(
            terminal_branch(&recursing_branches(4, e, 0, &[2, 1])),
            Some(0)
        );
        // Every branch recurses: none.
        let h = [vec![1, 2], vec![0], vec![1]];
        let r = recursing_branches(3, |i| h[i].clone(), 0, &[1, 2]);
        assert_eq!(terminal_branch(&r), None);
        // A branch that recurses only through another S-node still recurses.
        let k = [vec![1, 3], vec![2], vec![0], vec![]];
        let r = recursing_branches(4, |i| k[i].clone(), 0, &[1, 3]);
        assert_eq!(terminal_branch(&r), Some(1));
    }

    #[test]
    fn finds_the_cycle_and_only_where_no_select_breaks_it() {
        // 0 -> 1 -> 2 -> 0, and 3 -> 3.
        let g = [vec![1], vec![2], vec![0], vec![3]];
        assert_eq!(
            cycle_without_select(4, |i| g[i].clone()),
            Some(vec![0, 1, 2, 0])
        );
        // Node 2 is an S-node: the big cycle is broken, the self-loop is not.
        let cut = |i: usize| if i == 2 { vec![] } else { g[i].clone() };
        assert_eq!(cycle_without_select(4, cut), Some(vec![3, 3]));
        let dag = [vec![1, 2], vec![2], vec![]];
        assert_eq!(cycle_without_select(3, |i| dag[i].clone()), None);
    }

    #[test]
    fn components_are_numbered_after_what_they_reach() {
        // 0 → 1 ⇄ 2 → 3, and 4 alone.
        let edges = |i: usize| match i {
            0 => vec![1],
            1 => vec![2],
            2 => vec![1, 3],
            _ => vec![],
        };
        let (comp, count) = components(5, edges);
        assert_eq!(count, 4);
        assert_eq!(comp[1], comp[2]);
        assert!(comp[0] > comp[1] && comp[1] > comp[3]);
        // A chain longer than any stack would hold recursively.
        let (comp, count) = components(
            200_000,
            |i| if i + 1 < 200_000 { vec![i + 1] } else { vec![] },
        );
        assert_eq!(count, 200_000);
        assert!(comp[0] > comp[199_999]);
    }
}
