//! Light nodes take mass from their patch (an adaptation pass's last part).

use super::LIGHT;
use crate::solver::{Model, NONE};

impl Model {
    /// Nodes lighter than [`LIGHT`] of their material's density over their
    /// smoothing area (their domain grew while their mass stayed: a
    /// stretched surface) take mass from the nodes of their patch that may
    /// be joined to them, by the insertion's rule: up to the group's mean
    /// density, from those above it in proportion to their excess. The
    /// light node's velocity and state become the mass-weighted mean of
    /// what it carries, so mass and momentum are kept to round-off. Returns
    /// how many nodes took mass.
    pub(super) fn rebalance_light_nodes(&mut self) -> usize {
        let area = self.mesh.smoothing_areas();
        let density = |m: &Model, j: usize| {
            let (g, i) = m.node_group[j];
            m.groups[g as usize].density(i as usize)
        };
        let light: Vec<usize> = (0..self.x.len())
            .filter(|&j| {
                self.node_group[j].0 != NONE
                    && area[j] > 0.0
                    && self.mass[j] < LIGHT * density(self, j) * area[j]
            })
            .collect();
        let mut count = 0;
        for j in light {
            let area = self.mesh.smoothing_areas();
            let donors: Vec<usize> = self
                .mesh
                .patch(j)
                .iter()
                .map(|&d| d as usize)
                .filter(|&d| d != j && self.joinable(d, j))
                .collect();
            let (dm, da) = donors.iter().fold((self.mass[j], area[j]), |(a, b), &d| {
                (a + self.mass[d], b + area[d])
            });
            let rho = dm / da;
            let want = rho * area[j] - self.mass[j];
            let excess: Vec<(usize, f64)> = donors
                .iter()
                .map(|&d| (d, (self.mass[d] - rho * area[d]).max(0.0)))
                .filter(|e| e.1 > 0.0)
                .collect();
            let total: f64 = excess.iter().map(|e| e.1).sum();
            if !(want > 0.0 && total > 0.0) {
                continue;
            }
            let f = (want / total).min(1.0);
            let mut sources = vec![(j, self.mass[j])];
            for &(d, e) in &excess {
                let give = f * e;
                let frac = give / self.mass[d];
                self.mass[d] -= give;
                self.initial_area[j] += frac * self.initial_area[d];
                self.initial_area[d] -= frac * self.initial_area[d];
                sources.push((d, give));
            }
            let mj: f64 = sources.iter().map(|s| s.1).sum();
            let mix = |f: &[[f64; 2]]| {
                sources.iter().fold([0.0; 2], |a, &(k, w)| {
                    [a[0] + w / mj * f[k][0], a[1] + w / mj * f[k][1]]
                })
            };
            let (v, a, u) = (mix(&self.v), mix(&self.a), mix(&self.u));
            // The light node keeps its position; its displacement is the
            // mean, and its initial position follows.
            self.v[j] = v;
            self.a[j] = a;
            self.u[j] = u;
            self.x0[j] = [self.x[j][0] - u[0], self.x[j][1] - u[1]];
            self.mass[j] = mj;
            let (g, i) = self.node_group[j];
            let points: Vec<(usize, f64)> = sources
                .iter()
                .map(|&(k, w)| (self.node_group[k].1 as usize, w / mj))
                .collect();
            self.groups[g as usize].mix_point(i as usize, &points);
            count += 1;
        }
        count
    }
}
