//! Union-find over vertex or piece labels stored as parent links.

/// Root of `x` in a union-find forest stored as parent links, halving the path
/// on the way up.
pub(crate) fn find_root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}
