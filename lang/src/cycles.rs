//! The one rule no single node can check: a cycle of the graph that passes no S-node (`if`)
//! recurses forever, whatever the parameters. The compiler reports it at a node's span; the
//! runtime checks hand-built graphs with the same search.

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
