#!/usr/bin/env python3
# Binary-collision prediction of Eq. 3 on C and C_pair (docs/analyses/xi.md, "ξ_el: what our definitions give").
# Diameters uniform in [1-D, 1+D] (sigma = 1), discs of uniform density: m ∝ d^2. A pair (i, j) collides
# at distance d_ij = (d_i + d_j)/2 at a rate ∝ d_ij * s_ij (2D cross-section times the mean approach
# speed), the normal relative velocity at collision is Rayleigh(s_ij) (E g_n^2 = 2 s_ij^2), the impulse
# J = (1+e) mu_ij g_n. s_ij^2 = T (1/m_i + 1/m_j) (equipartition, "equal T") or 2 T (equal velocity
# variance, "equal v"). Weights per collision: 1 (per-frame C with one collision per frame), J^2 (pooled C).
# Eq. 3 on the area-normalised C gives the weighted harmonic mean of d; on C_pair, C_pair(d) is
# -E[J^2 | d] / <J^2> (pooled) or -1 (per-frame), and Eq. 3 gives the mean of d weighted by it over
# the support of d (not by the collision frequency).
import math, sys
def predict(D, model, n=300, nb=300):
    ds = [1 - D + 2 * D * (k + 0.5) / n for k in range(n)] if D > 0 else [1.0]
    num = {"pf": 0.0, "pool": 0.0}; den = {"pf": 0.0, "pool": 0.0}
    lo, hi = 1 - D, 1 + D
    binJ = [0.0] * nb; binW = [0.0] * nb
    for di in ds:
        for dj in ds:
            d = 0.5 * (di + dj); mi, mj = di * di, dj * dj
            mu = mi * mj / (mi + mj)
            s2 = (1 / mi + 1 / mj) if model == "equalT" else 2.0
            rate = d * math.sqrt(s2)
            J2 = mu * mu * 2 * s2
            for k, w in (("pf", rate), ("pool", rate * J2)):
                num[k] += w; den[k] += w / d
            b = min(nb - 1, int((d - lo) / (hi - lo + 1e-300) * nb)) if D > 0 else 0
            binJ[b] += rate * J2; binW[b] += rate
    out = {k: num[k] / den[k] for k in num}
    # C_pair: bins populated; value E[J^2|d] (pooled) or 1 (per-frame)
    cen = [lo + (hi - lo) * (b + 0.5) / nb for b in range(nb)] if D > 0 else [1.0]
    pop = [b for b in range(len(cen)) if binW[b] > 0]
    out["pair_pf"] = sum(cen[b] for b in pop) / len(pop)
    v = {b: binJ[b] / binW[b] for b in pop}
    out["pair_pool"] = sum(cen[b] * v[b] for b in pop) / sum(v[b] for b in pop)
    # arithmetic means, for the comparison with a reading without the area division
    return out
print("D/sigma,model,xi_C_per_frame,xi_C_pooled,xi_Cpair_per_frame,xi_Cpair_pooled")
for D in [0, 0.1, 0.2, 0.26, 0.3, 0.4, 0.5, 0.6]:
    for model in ("equalT", "equalv"):
        o = predict(D, model)
        print(f"{D},{model},{o['pf']:.4f},{o['pool']:.4f},{o['pair_pf']:.4f},{o['pair_pool']:.4f}")

# What weighting would give the paper's 0.785 at D = 0.26? Eq. 3 on a negative-only C is a weighted
# (harmonic) mean of the contact distances, so it lies in [1 - D, 1 + D] whatever the weights. Extra
# weight d^-k on top of the collision rate (equal v, per collision): the k that reaches 0.785.
def extra(D, k, n=200):
    ds = [1 - D + 2 * D * (a + 0.5) / n for a in range(n)]
    num = den = 0.0
    for di in ds:
        for dj in ds:
            d = 0.5 * (di + dj); w = d * d ** (-k)
            num += w; den += w / d
    return num / den
for k in (0, 5, 10, 20, 30, 40):
    print(f"D=0.26 extra weight d^-{k}: xi = {extra(0.26, k):.4f}")
lo, hi = 0.74, 1.26
# fraction of pairs (uniform diameters) with d_ij < 0.8: sum of two uniforms < 1.6
print("pairs with d_ij < 0.8 sigma:", round(((1.6 - 2 * lo) / (hi - lo)) ** 2 / 2, 4))
