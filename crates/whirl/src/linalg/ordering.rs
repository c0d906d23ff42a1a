//! Reverse Cuthill–McKee ordering to reduce the bandwidth of the global
//! matrices when bodies or links couple distant DOFs. Written here because it
//! is ~50 lines and no well-kept pure-Rust crate offers it on plain
//! adjacency lists without pulling a graph library.

/// RCM permutation `perm[new] = old` of a symmetric pattern given as
/// adjacency lists.
pub fn reverse_cuthill_mckee(adj: &[Vec<usize>]) -> Vec<usize> {
    let n = adj.len();
    let deg: Vec<usize> = adj.iter().map(|a| a.len()).collect();
    let mut visited = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        // start each component at an unvisited node of minimum degree
        let start = (0..n)
            .filter(|&i| !visited[i])
            .min_by_key(|&i| (deg[i], i))
            .unwrap_or(0);
        visited[start] = true;
        let mut head = order.len();
        order.push(start);
        while head < order.len() {
            let v = order[head];
            head += 1;
            let mut nb: Vec<usize> = adj[v].iter().copied().filter(|&u| !visited[u]).collect();
            nb.sort_by_key(|&u| (deg[u], u));
            nb.dedup();
            for u in nb {
                if !visited[u] {
                    visited[u] = true;
                    order.push(u);
                }
            }
        }
    }
    order.reverse();
    order
}

/// (lower, upper) bandwidth of a pattern under `iperm[old] = new`.
pub fn bandwidth(pattern: &[(usize, usize)], iperm: &[usize]) -> (usize, usize) {
    let mut kl = 0;
    let mut ku = 0;
    for &(i, j) in pattern {
        let (a, b) = (iperm[i], iperm[j]);
        if a > b {
            kl = kl.max(a - b);
        } else {
            ku = ku.max(b - a);
        }
    }
    (kl, ku)
}
