#!/usr/bin/env python3
"""The table work of scripts/reproduce.sh: reads the batch tables (OUT/tables/*.json, written by
`grancorr-analyze batch`), writes the figures' CSV tables and fills docs/reproduction.md from its
template. Standard library only (the script must run where only the Debian build deps are).

  tables.py dt-plan MAIN.json NU_LIST FACTOR...   lines "factor nu dt" for the figxi inset
  tables.py dt-of TABLE.json E NU [FACTOR]       FACTOR x the time step of the run (e, nu) of TABLE
  tables.py pdf-runs MAIN.json                    trajectories whose P(f) forcedists draws
  tables.py select OUT TABLE FILTER...            results files of the runs of TABLE that pass
  tables.py xi-el-sigma OUT | xi-el-length OUT    the measured xi_el (Delta = 0.26 sigma)
  tables.py csv OUT FIGDIR                        the CSV tables beside the figures
  tables.py page OUT TEMPLATE PAGE [--mode M ...] fills TEMPLATE's @NAME@ placeholders
"""
import csv
import io
import json
import math
import os
import platform
import re
import subprocess
import sys

SIGMA = 1.4          # nominal mean diameter (the option's default); Delta/sigma uses it
PAPER_XI_EL = 0.785  # the paper's xi_el / sigma
THRESHOLD = 1.25     # the paper's xi/xi_el of the network transition


def load(out, name):
    path = os.path.join(out, "tables", name + ".json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        t = json.load(f)
    for r in t.get("runs", []):
        r["_table"] = name
    return t


def runs(table):
    return [r for r in (table or {}).get("runs", []) if r.get("status") == "ok"]


def num(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def close(a, b):
    return abs(a - b) < 1e-9


def trajectory(out, table, run):
    """The run's trajectory in this OUT (a copied or moved OUT keeps the runs under runs/SWEEP, the
    table under the same name; the path recorded in the table otherwise)."""
    local = os.path.join(out, "runs", table, os.path.basename(run["path"]))
    return local if os.path.exists(local) else run["path"]


def stem(run):
    return os.path.splitext(os.path.basename(run["path"]))[0]


def results_file(out, table, run):
    return os.path.join(out, "res", table, stem(run) + ".results.h5")


def write_csv(path, header, rows):
    """Writes only when the content changes, so that figures made from it stay up to date."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow(["NaN" if (isinstance(v, float) and not math.isfinite(v)) else
                    (f"{v:.6g}" if isinstance(v, float) else v) for v in row])
    text = buf.getvalue()
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def nan(x):
    return x if num(x) else float("nan")


def xi_over_sigma(r):
    return nan(r.get("xi_integral_ratio")) / r["sigma"], nan(r.get("xi_integral_ratio_err")) / r["sigma"]


# --- subcommands used while the script runs ---------------------------------------------------
def dt_plan(main_json, nu_list, *factors):
    with open(main_json) as f:
        table = json.load(f)
    for token in nu_list.split(","):
        for r in runs(table):
            if close(r["e"], 0.0) and close(r["mu"], 0.0) and close(r["nu"], float(token)):
                for fac in factors:
                    print(fac, token, f"{float(fac) * r['dt']:.6g}")


def dt_of(table_json, e, nu, factor="1"):
    """FACTOR x the time step of the run (e, nu) of a table: its default, which batch records."""
    with open(table_json) as f:
        table = json.load(f)
    for r in runs(table):
        if close(r["e"], float(e)) and close(r["nu"], float(nu)):
            print(f"{float(factor) * r['dt']:.6g}")
            return
    raise SystemExit(f"tables.py: no run e = {e}, nu = {nu} in {table_json}")


PDF_A_NU = 0.7
PDF_B_E = 0.75


def pdf_runs(main_json):
    """forcedists' runs of the main grid (nu = 0.7; e = 0.75; and e = 0.25, whose peak loss the page
    discusses) and every run of the fmax scan."""
    out = os.path.dirname(os.path.dirname(os.path.abspath(main_json)))
    for r in runs(load(out, "main")):
        if close(r["nu"], PDF_A_NU) or close(r["e"], PDF_B_E) or close(r["e"], 0.25):
            print("main", r["path"])
    for r in runs(load(out, "fmax")):
        print("fmax", r["path"])


def pdf_dir(out, r):
    return os.path.join(out, "pdf", r["_table"], stem(r))


def kde_peak_bc(out, r):
    """The same for P(f_bc), the binary-collision forces of Eq. 4."""
    path = os.path.join(pdf_dir(out, r), "kde.csv")
    if not os.path.exists(path):
        return float("nan")
    with open(path) as f:
        rows = [(float(x["f"]), float(x["density_bc"])) for x in csv.DictReader(f)]
    return max(rows, key=lambda t: t[1])[0] if rows else float("nan")


def kde_peak(out, r):
    """The f of the largest KDE density (forces' kde.csv, grid 0.025): the raw location of the
    maximum, which forces reports as f_max = 0 when it lies within one bandwidth of 0."""
    path = os.path.join(pdf_dir(out, r), "kde.csv")
    if not os.path.exists(path):
        return float("nan")
    with open(path) as f:
        rows = [(float(x["f"]), float(x["density"])) for x in csv.DictReader(f)]
    return max(rows, key=lambda t: t[1])[0] if rows else float("nan")


def select(out, name, *filters):
    table = load(out, name)
    chosen = []
    limit = None
    for r in runs(table):
        ok = True
        for flt in filters:
            key, _, want = flt.partition("=")
            if key == "limit":
                limit = int(want)
                continue
            v = r.get(key)
            if want == "finite":
                ok = ok and num(v)
            elif isinstance(v, str):
                ok = ok and v == want
            else:
                ok = ok and num(v) and any(close(v, float(w)) for w in want.split(","))
        if ok:
            chosen.append(r)
    if limit is not None:   # the best-measured runs (smallest a0 error), in nu order
        chosen = sorted(sorted(chosen, key=lambda r: nan(r.get("a0_err")))[:limit], key=lambda r: (r["e"], r["nu"]))
    for r in chosen:
        print(results_file(out, name, r))


def xi_el(out, variant="eq2"):
    """xi_el and its error (lengths) and the mean diameter, from the Delta = 0.26 sigma run."""
    rs = runs(load(out, "delta0.260-" + variant))
    if not rs or not num(rs[0].get("xi_integral_ratio")):
        return float("nan"), float("nan"), SIGMA
    r = rs[0]
    return r["xi_integral_ratio"], nan(r.get("xi_integral_ratio_err")), r["sigma"]


# --- the measurements behind the explanations -------------------------------------------------------
def h5_numbers(path, dataset):
    """The numbers of one HDF5 dataset, flattened, read with h5dump (hdf5-tools; Python's standard
    library has no HDF5 reader). None when h5dump or the dataset is missing."""
    try:
        res = subprocess.run(["h5dump", "-d", dataset, "-y", "-w", "0", path], capture_output=True, text=True)
    except OSError:
        return None
    if res.returncode != 0:
        return None
    m = re.search(r"DATA \{(.*?)\}", res.stdout, re.S)
    if not m:
        return None
    return [float(x) for x in re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|nan|-nan", m.group(1))
            if x not in ("nan", "-nan")] if "nan" not in m.group(1) else [
        float(x) for x in re.split(r"[,\s]+", m.group(1).strip()) if x]


def eq5_chi2(theta, ratio, se, theta0=None):
    """Weighted least squares of ratio - 1 = -a0 sin 2(theta - theta0): (a0, theta0, chi2, dof), theta0
    fitted (linear in u = a0 cos 2 theta0, v = a0 sin 2 theta0, as aniso's fit_eq5) or fixed."""
    pts = [(t, r - 1.0, 1.0 / e ** 2) for t, r, e in zip(theta, ratio, se) if math.isfinite(r) and e > 0]
    if theta0 is not None:
        g = [(-math.sin(2 * (t - theta0)), y, w) for t, y, w in pts]
        a0 = sum(w * gi * y for gi, y, w in g) / sum(w * gi * gi for gi, y, w in g)
        return a0, theta0, sum(w * (y - a0 * gi) ** 2 for gi, y, w in g), len(pts) - 1
    # y = -u sin 2t + v cos 2t
    A = [[0.0, 0.0], [0.0, 0.0]]
    b = [0.0, 0.0]
    for t, y, w in pts:
        x = (-math.sin(2 * t), math.cos(2 * t))
        for i in range(2):
            b[i] += w * x[i] * y
            for j in range(2):
                A[i][j] += w * x[i] * x[j]
    det = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    u = (A[1][1] * b[0] - A[0][1] * b[1]) / det
    vv = (A[0][0] * b[1] - A[1][0] * b[0]) / det
    chi2 = sum(w * (y - (-u * math.sin(2 * t) + vv * math.cos(2 * t))) ** 2 for t, y, w in pts)
    return math.hypot(u, vv), 0.5 * math.atan2(vv, u), chi2, len(pts) - 2


def axis_rotation(xx, xy, yy):
    """The major principal axis of a symmetric 2 x 2 tensor, minus 3 pi/4 (the compressional axis
    of the strain rate), in (-pi/2, pi/2]: positive is towards the flow direction."""
    phi = 0.5 * math.atan2(2 * xy, xx - yy) % math.pi
    return phi - 3 * math.pi / 4


def principal_axes(traj):
    """The rotations (axis_rotation) of the contact-normal fabric sum n n over every recorded
    contact, of the force-weighted fabric sum F_n n n, and of the time-averaged stress; NaN each
    when its datasets cannot be read."""
    nan3 = [float("nan")] * 3
    n, f, st = (h5_numbers(traj, d) for d in ("/contacts/normal", "/contacts/force_normal", "/observables/stress/value"))
    if n and f and len(n) == 2 * len(f):
        nx, ny = n[0::2], n[1::2]
        nan3[0] = axis_rotation(sum(x * x for x in nx), sum(x * y for x, y in zip(nx, ny)), sum(y * y for y in ny))
        nan3[1] = axis_rotation(sum(w * x * x for w, x in zip(f, nx)), sum(w * x * y for w, x, y in zip(f, nx, ny)),
                                sum(w * y * y for w, y in zip(f, ny)))
    if st and len(st) % 4 == 0:
        nan3[2] = axis_rotation(sum(st[0::4]), sum(st[1::4]), sum(st[3::4]))
    return nan3


def fdrop_variants(out):
    """(name, runs) of the f_max drop at e = 0.75: the default (fmax grid and main), half and twice
    the time step, twice the grains."""
    main = runs(load(out, "main"))
    base = [r for r in runs(load(out, "fmax")) + [r for r in main if close(r["e"], 0.75) and r["nu"] >= 0.74 - 1e-9]]
    out_v = [("default", base)]
    for name, label in (("fdrop-dt0.5", "dt x 0.5"), ("fdrop-dt2", "dt x 2"), ("fdrop-N", "N x 2")):
        rs = runs(load(out, name))
        if rs:
            out_v.append((label, rs))
    return out_v


def friction_runs(out):
    """The runs at the friction test's nu (e = 0): seed 1 from main and the mu sweeps, the other
    seeds, and e_t = 0.5. Each run carries its seed as _seed."""
    chosen = []
    seed_tables = sorted(n[:-5] for n in os.listdir(os.path.join(out, "tables"))
                         if re.fullmatch(r"seed[0-9]+\.json", n))
    nus = {round(r["nu"], 6) for n in seed_tables for r in runs(load(out, n))}
    for name in ["main", "mu0.1", "mu0.5"] + seed_tables + ["et0.5"]:
        seed = int(name[4:]) if name.startswith("seed") else 1
        for r in runs(load(out, name)):
            if close(r["e"], 0) and round(r["nu"], 6) in nus:
                r["_seed"] = seed
                chosen.append(r)
    return sorted(chosen, key=lambda r: (r["e_t"], r["mu"], r["_seed"]))


def theta0_study(out):
    """theta0 against the paper's 0.013: per network-regime run, chi2 with theta0 free and fixed;
    theta0 against e, nu, window and dt; the rotation of the stress axis beside it."""
    rows = []
    for name in ["main", "angle"] + [n for n in (open(os.path.join(out, "dt-tables.txt")).read().split()
                                            if os.path.exists(os.path.join(out, "dt-tables.txt")) else [])]:
        for r in runs(load(out, name)):
            if not num(r.get("a0")) or not num(r.get("theta0_err")):
                continue
            res = results_file(out, name, r)
            th, ra, se = (h5_numbers(res, "/aniso/" + d) for d in ("theta", "ratio", "ratio_se"))
            if not th or not ra or not se or len(th) != len(ra):
                continue
            a_free, t_free, c_free, d_free = eq5_chi2(th, ra, se)
            a_fix, _, c_fix, d_fix = eq5_chi2(th, ra, se, 0.013)
            fab_n, fab_f, stress = principal_axes(trajectory(out, name, r)) if r.get("regime") == "network" else [
                float("nan")] * 3
            rows.append({"table": name, "nu": r["nu"], "e": r["e"], "frames": r["frames"], "dt": r["dt"],
                         "regime": r.get("regime"), "a0": r["a0"], "theta0": r["theta0"], "theta0_err": r["theta0_err"],
                         "chi2_free": c_free, "dof_free": d_free, "chi2_fixed": c_fix, "dof_fixed": d_fix,
                         "a0_fixed": a_fix, "ratio": nan(r.get("xi_ratio")),
                         "temperature": nan(r.get("temperature")), "pressure": nan(r.get("pressure")),
                         "fabric_rotation": fab_n, "force_fabric_rotation": fab_f, "stress_rotation": stress})
    return rows


# --- the CSV tables -----------------------------------------------------------------------------
def make_csv(out, fig):
    main = runs(load(out, "main"))
    rows = []
    for r in sorted(main, key=lambda r: (r["e"], r["nu"])):
        x, xe = xi_over_sigma(r)
        rows.append([r["e"], r["nu"], x, xe, nan(r.get("xi_ratio")), nan(r.get("xi_ratio_err")), r["regime"],
                     nan(r.get("z")), nan(r.get("f_max")), nan(r.get("ks")), r["N"], r["frames"], r["dt"]])
    write_csv(os.path.join(fig, "figxi.csv"),
              ["e", "nu", "xi_over_sigma", "xi_over_sigma_err", "xi_ratio", "xi_ratio_err", "regime", "z", "f_max",
               "ks", "N", "frames", "dt"], rows)

    # The inset: e = 0 at the default dt (factor 1, the main grid) and at multiples of it.
    base = {round(r["nu"], 6): r["dt"] for r in main if close(r["e"], 0) and close(r["mu"], 0)}
    plan = os.path.join(out, "dt-tables.txt")
    names = open(plan).read().split() if os.path.exists(plan) else []
    dtr = [r for n in names for r in runs(load(out, n))]
    inset_nu = {round(r["nu"], 6) for r in dtr}
    rows = []
    for r in [r for r in main if close(r["e"], 0) and close(r["mu"], 0) and round(r["nu"], 6) in inset_nu] + dtr:
        x, xe = xi_over_sigma(r)
        fac = r["dt"] / base.get(round(r["nu"], 6), float("nan"))
        rows.append([f"{fac:.3g}", r["nu"], r["dt"], x, xe])
    rows.sort(key=lambda row: (float(row[0]), row[1]))
    write_csv(os.path.join(fig, "figxi_inset.csv"), ["dt_factor", "nu", "dt", "xi_over_sigma", "xi_over_sigma_err"],
              rows)

    rows = []
    for variant, label in (("eq2", "C per-frame"), ("pair", "C_pair per-frame"), ("pooled", "C pooled"),
                           ("pooled-pair", "C_pair pooled")):
        for name in sorted(os.listdir(os.path.join(out, "tables"))):
            m = re.fullmatch(r"delta([0-9.]+)-" + re.escape(variant) + r"\.json", name)
            if not m:
                continue
            for r in runs(load(out, name[:-5])):
                if num(r.get("xi_integral_ratio")):
                    rows.append([label, r["delta"] / SIGMA, r["xi_integral_ratio"] / r["sigma"],
                                 nan(r.get("xi_integral_ratio_err")) / r["sigma"], r["nu"], r["e"], r["frames"]])
    rows.append(["paper (Delta = 0.26)", 0.26, PAPER_XI_EL, float("nan"), float("nan"), float("nan"), float("nan")])
    write_csv(os.path.join(fig, "xielastic.csv"),
              ["definition", "delta_over_sigma", "xi_el_over_sigma", "xi_el_over_sigma_err", "nu", "e", "frames"],
              rows)

    rows = []
    for r in [r for r in main if close(r["e"], 0)] + runs(load(out, "mu0.1")) + runs(load(out, "mu0.5")):
        x, xe = xi_over_sigma(r)
        rows.append([r["mu"], r["nu"], x, xe, nan(r.get("xi_ratio")), r["regime"]])
    rows.sort(key=lambda row: (row[0], row[1]))
    write_csv(os.path.join(fig, "figmuxi.csv"),
              ["mu", "nu", "xi_over_sigma", "xi_over_sigma_err", "xi_ratio", "regime"], rows)

    b_nu = (0.5, 0.7, 0.77, 0.79, 0.81)   # (b): five states, one decade apart, so that they stay apart
    for part, pick in (("a", lambda r: close(r["nu"], PDF_A_NU)),
                       ("b", lambda r: close(r["e"], PDF_B_E) and any(close(r["nu"], x) for x in b_nu))):
        chosen = sorted([r for r in main if pick(r)], key=lambda r: (r["e"], r["nu"]) if part == "a" else r["nu"])
        rows = []
        for k, r in enumerate(chosen):
            path = os.path.join(pdf_dir(out, r), "pdf_linear.csv")
            if not os.path.exists(path):
                continue
            label = (f"e = {r['e']:g}" if part == "a" else f"ν = {r['nu']:g}") + f", ξ/ξ#del#u = {nan(r.get('xi_ratio')):.2f}"
            with open(path) as f:
                for p in csv.DictReader(f):
                    pv = float(p["p"])
                    if pv > 0:
                        rows.append([label, float(p["f_center"]), pv, float(p["p_error"]), pv * 10.0 ** (-k)])
        write_csv(os.path.join(fig, f"forcedists_{part}.csv"), ["run", "f", "p", "p_err", "p_offset"], rows)

    rows = []
    fm = runs(load(out, "fmax")) + [r for r in main if close(r["e"], 0.75) and r["nu"] >= 0.74 - 1e-9]
    for r in sorted(fm, key=lambda r: r["nu"]):
        rows.append([r["nu"], nan(r.get("f_max")), nan(r.get("f_max_err")), kde_peak(out, r), nan(r.get("xi_ratio")),
                     nan(r.get("xi_ratio_err")), nan(r.get("ks")), nan(r.get("z")), r["N"], r["frames"]])
    write_csv(os.path.join(fig, "fmaxclose.csv"),
              ["nu", "f_max", "f_max_err", "f_peak_kde", "xi_ratio", "xi_ratio_err", "ks", "z", "N", "frames"], rows)

    # The tests of the differences: theta0 (with the principal axes), the f_max drop, friction.
    rows = []
    for x in theta0_study(out):
        rows.append([x["table"], x["nu"], x["e"], x["frames"], x["dt"], x["regime"], x["ratio"], x["a0"], x["theta0"],
                     x["theta0_err"], x["chi2_free"], x["dof_free"], x["a0_fixed"], x["chi2_fixed"], x["dof_fixed"],
                     x["fabric_rotation"], x["force_fabric_rotation"], x["stress_rotation"]])
    write_csv(os.path.join(fig, "theta0.csv"),
              ["table", "nu", "e", "frames", "dt", "regime", "xi_ratio", "a0", "theta0", "theta0_err", "chi2_free",
               "dof_free", "a0_theta0_fixed", "chi2_theta0_fixed", "dof_theta0_fixed", "fabric_rotation",
               "force_fabric_rotation", "stress_rotation"], rows)
    rows = []
    for variant, rs in fdrop_variants(out):
        for r in sorted(rs, key=lambda r: r["nu"]):
            rows.append([variant, r["nu"], nan(r.get("f_max")), nan(r.get("f_max_err")), nan(r.get("xi_ratio")),
                         nan(r.get("xi_ratio_err")), nan(r.get("z")), r["dt"], r["N"], r["frames"]])
    write_csv(os.path.join(fig, "fdrop.csv"),
              ["variant", "nu", "f_max", "f_max_err", "xi_ratio", "xi_ratio_err", "z", "dt", "N", "frames"], rows)
    rows = []
    for r in friction_runs(out):
        x, xe = xi_over_sigma(r)
        rows.append([r["mu"], r["e_t"], r["_seed"], r["nu"], x, xe, nan(r.get("z")), nan(r.get("cluster_mean")),
                     nan(r.get("contacting_fraction")), nan(r.get("temperature")), nan(r.get("tau_over_p"))])
    write_csv(os.path.join(fig, "friction.csv"),
              ["mu", "e_t", "seed", "nu", "xi_over_sigma", "xi_over_sigma_err", "z", "cluster_mean",
               "contacting_fraction", "temperature", "tau_over_p"], rows)

    d = (load(out, "main") or {}).get("derived", {})
    rows = [[x["e"], x["mu"], nan(x.get("nu_bc")), nan(x.get("nu_bc_err")), x.get("crossings", 0)]
            for x in d.get("nu_bc", [])]
    write_csv(os.path.join(fig, "nubce.csv"), ["e", "mu", "nu_bc", "nu_bc_err", "crossings"], rows)
    rows = [[x["e"], x["mu"], nan(x.get("nu_c")), nan(x.get("nu_c_err")), nan(x.get("alpha")), x.get("note", "")]
            for x in d.get("nu_c", [])]
    write_csv(os.path.join(fig, "nuc.csv"), ["e", "mu", "nu_c", "nu_c_err", "alpha", "note"], rows)


# --- the page -------------------------------------------------------------------------------------
def fmt(v, e=None, digits=3):
    if not num(v):
        return "n/a"
    if e is None or not num(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def weighted_mean(pairs):
    """Inverse-variance mean; the error is scaled up by sqrt(chi2/dof) when the points scatter more
    than their errors say (they are different states, so some scatter is expected)."""
    pairs = [(v, e) for v, e in pairs if num(v) and num(e) and e > 0]
    if not pairs:
        return float("nan"), float("nan"), 0, float("nan")
    w = [1 / e ** 2 for _, e in pairs]
    m = sum(wi * v for wi, (v, _) in zip(w, pairs)) / sum(w)
    err = 1 / math.sqrt(sum(w))
    chi2 = sum(wi * (v - m) ** 2 for wi, (v, _) in zip(w, pairs))
    dof = len(pairs) - 1
    if dof > 0 and chi2 / dof > 1:
        err *= math.sqrt(chi2 / dof)
    return m, err, len(pairs), (chi2 / dof if dof > 0 else float("nan"))


def peak_loss(rs):
    """The two runs (sorted by nu) between which P(f) loses its peak: the last with f_max > 0 before
    the first with f_max = 0 (forces reports 0 when the maximum is at 0 within its resolution)."""
    rs = sorted([r for r in rs if num(r.get("f_max"))], key=lambda r: r["nu"])
    for a, b in zip(rs, rs[1:]):
        if a["f_max"] > 0 and b["f_max"] == 0:
            return a, b
    return None, None


def drop_bracket(rs):
    """The neighbouring runs (in nu) between which f_max goes from significantly above 0 (more than
    2 errors) to consistent with 0 (within 2 errors, or 0): the drop of the f_max study, where a
    KDE maximum a bandwidth or so above 0 is not yet at 0 for forces but is within its error."""
    rs = sorted([r for r in rs if num(r.get("f_max"))], key=lambda r: r["nu"])
    err = lambda r: nan(r.get("f_max_err")) if num(r.get("f_max_err")) else 0.0
    for a, b in zip(rs, rs[1:]):
        if a["f_max"] > 2 * err(a) and b["f_max"] <= 2 * err(b):
            return a, b
    return None, None


def verdict(ok, text_ok="agrees", text_no="differs"):
    return text_ok if ok else text_no


def page(out, template, dest, opts):
    fig = os.path.join(os.path.dirname(dest), "reproduction")
    rel = os.path.basename(fig)
    v = {}
    main_t = load(out, "main")
    main = runs(main_t)
    fmax = runs(load(out, "fmax"))

    # Provenance.
    def sh(cmd):
        try:
            return subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=os.path.dirname(
                os.path.abspath(template))).stdout.strip()
        except OSError:
            return ""
    cpu_model = ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu_model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    v["MACHINE"] = f"{platform.node()}: {os.cpu_count()} CPUs ({cpu_model or platform.machine()}), {platform.system()} {platform.release()}"
    v["DATE"] = sh("date -u '+%Y-%m-%d %H:%M UTC'")
    rev = sh("git rev-parse --short=12 HEAD")
    dirty = sh("git status --porcelain --untracked-files=no -- analyze sim formats support")
    v["REVISION"] = rev + (" (with uncommitted changes in the sources)" if dirty else "")
    v["MODE"] = opts.get("mode", "?")
    cpu = float(opts.get("cpu", "nan"))
    v["CPU"] = f"{cpu:.0f} CPU s = {cpu / 60:.1f} CPU-minutes" if num(cpu) else "n/a"
    v["JOBS"] = opts.get("jobs", "?")
    stages = []
    path = os.path.join(out, "stages.tsv")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                p = line.rstrip("\n").split("\t")
                if len(p) == 4:
                    stages.append(p)
    groups = {}
    for name, wall, c, _ in stages:
        words = name.split()
        key = words[0] + (" " + re.sub(r"[-0-9.].*$", "", words[1]) if len(words) > 1 and words[0] in (
            "sweep", "batch") else "")
        g = groups.setdefault(key, [0, 0.0, 0])
        g[0] += int(wall)
        g[1] += float(c)
        g[2] += 1
    lines = ["| stages | count | wall s | CPU s |", "|---|---|---|---|"]
    for k in sorted(groups, key=lambda k: -groups[k][1]):
        g = groups[k]
        lines.append(f"| {k} | {g[2]} | {g[0]} | {g[1]:.0f} |")
    v["STAGES"] = "\n".join(lines)
    sweeps = []
    rd = os.path.join(out, "runs")
    listed = os.path.join(out, "sweeps.txt")
    for name in (open(listed).read().split() if os.path.exists(listed) else []):
        a = os.path.join(rd, name, ".reproduce-args")
        if os.path.exists(a):
            with open(a) as f:
                args = f.readline().strip()
            sweeps.append(f"- `{name}`: `grancorr-sim sweep {args}`")
    v["SWEEPS"] = "\n".join(sweeps) if sweeps else "(none)"
    plan = os.path.join(out, "dt-tables.txt")
    tests = [n for n in (open(listed).read().split() if os.path.exists(listed) else [])
             if n == "angle" or n.startswith(("fdrop-", "seed", "et"))]   # the differences' tests
    names = ["main", "fmax", "mu0.1", "mu0.5"] + (open(plan).read().split() if os.path.exists(plan) else []) + tests
    v["NRUNS"] = str(sum(len(runs(load(out, n))) for n in names))
    if main:
        v["N"] = f"{main[0]['N']:.0f}"
        v["FRAMES"] = f"{main[0]['frames']:.0f}"
    else:
        v["N"] = v["FRAMES"] = "n/a"

    # Figures: an image link, or why it is missing.
    for name in ("figxi", "figxi_plot", "figxi_inset", "figcl", "figcl_log", "xielastic", "figmuxi", "e0anglexi",
                 "anglexicollapse", "figkineticpdf", "forcedists_a", "forcedists_b", "fmaxclose", "fmax_nu",
                 "nubce", "phasediagram", "phasediagram_nuc"):
        png = os.path.join(fig, name + ".png")
        if os.path.exists(png):
            v["IMG_" + name] = f"![{name}]({rel}/{name}.png)"
        else:
            why = ("this build's `grancorr-analyze` has no `figure` subcommand" if opts.get("have_figure") == "0"
                   else "the figure was not drawn (see the log)")
            v["IMG_" + name] = f"*({name}.png not made: {why})*"

    # xi_el.
    xe, xee, sig = xi_el(out, "eq2")
    v["XI_EL"] = fmt(xe / sig, xee / sig)
    v["XI_EL_SCALE"] = f"{xe / sig / PAPER_XI_EL:.2f}" if num(xe) else "n/a"
    v["XI_EL_THR"] = f"{THRESHOLD / (xe / sig / PAPER_XI_EL):.2f}" if num(xe) else "n/a"
    v["XI_EL_VERDICT"] = verdict(num(xe) and abs(xe / sig - PAPER_XI_EL) < 2 * xee / sig, "agrees",
                                 f"differs ({(xe / sig - PAPER_XI_EL) / (xee / sig):+.0f} σ of ours)" if num(xee) and xee > 0 else "differs")
    for variant in ("pair", "pooled", "pooled-pair"):
        a, b, s = xi_el(out, variant)
        v["XI_EL_" + variant.upper().replace("-", "_")] = fmt(a / s, b / s)
    el_rows = []
    path = os.path.join(fig, "xielastic.csv")
    if os.path.exists(path):
        with open(path) as f:
            el_rows = list(csv.DictReader(f))
    by = {}
    for r in el_rows:
        by.setdefault(r["definition"], []).append(r)
    lines = ["| Δ/σ | " + " | ".join(by) + " |", "|---" * (len(by) + 1) + "|"]
    deltas = sorted({float(r["delta_over_sigma"]) for r in el_rows})
    for d in deltas:
        cells = []
        for k in by:
            m = [r for r in by[k] if close(float(r["delta_over_sigma"]), d)]
            cells.append(fmt(float(m[0]["xi_el_over_sigma"]), float(m[0]["xi_el_over_sigma_err"])) if m else "")
        lines.append(f"| {d:.3g} | " + " | ".join(cells) + " |")
    v["XI_EL_TABLE"] = "\n".join(lines) if el_rows else "(no xielastic runs)"
    v["XI_EL_MIN"] = "n/a"
    if "C per-frame" in by:
        rr = sorted(by["C per-frame"], key=lambda r: float(r["xi_el_over_sigma"]))
        v["XI_EL_MIN"] = f"{float(rr[0]['xi_el_over_sigma']):.3f}σ at Δ = {float(rr[0]['delta_over_sigma']):.2g}σ"
    shapes = []
    for k, rows in by.items():
        pts = sorted((float(r["delta_over_sigma"]), float(r["xi_el_over_sigma"])) for r in rows)
        if len(pts) < 2:
            continue
        dmin, vmin = min(pts, key=lambda t: t[1])
        shapes.append(f"{k}: smallest {vmin:.3f} at Δ = {dmin:g}σ, {pts[0][1]:.3f} at Δ = {pts[0][0]:g}σ and "
                      f"{pts[-1][1]:.3f} at Δ = {pts[-1][0]:g}σ")
    v["XI_EL_SHAPES"] = "; ".join(shapes) or "n/a"
    v["XI_EL_FRAMES"] = f"{float(el_rows[0]['frames']):.0f}" if el_rows else "n/a"

    # a0, theta0: inverse-variance means over the network-regime runs of the main grid.
    net = [r for r in main if r.get("regime") == "network"]
    a0, a0e, na, a0chi = weighted_mean([(r.get("a0"), r.get("a0_err")) for r in net])
    t0, t0e, nt, t0chi = weighted_mean([(r.get("theta0"), r.get("theta0_err")) for r in net])
    v["A0"] = fmt(a0, a0e, 2)
    v["THETA0"] = fmt(t0, t0e, 2)
    v["A0_N"] = str(na)
    v["A0_CHI2"] = fmt(a0chi, None, 2)
    v["THETA0_CHI2"] = fmt(t0chi, None, 2)
    v["A0_VERDICT"] = verdict(num(a0) and abs(a0 - 0.21) <= 2 * a0e)
    v["THETA0_VERDICT"] = verdict(num(t0) and abs(t0 - 0.013) <= 2 * t0e)
    ar = sorted([r for r in net if num(r.get("a0"))], key=lambda r: r["a0"])
    pooled_fit = "n/a (no collapse figure)"
    logp = os.path.join(out, "reproduce.log")
    if os.path.exists(logp):
        hits = [l.strip() for l in open(logp, errors="replace") if l.startswith("Eq. 5 pooled over")]
        if hits:
            pooled_fit = hits[-1]
    v["A0_POOLED"] = pooled_fit
    v["A0_RANGE"] = f"{ar[0]['a0']:.2f}–{ar[-1]['a0']:.2f}" if ar else "n/a"

    # nu_bc(e), nu_c(e).
    d = (main_t or {}).get("derived", {})
    bc = sorted([x for x in d.get("nu_bc", []) if close(x["mu"], 0)], key=lambda x: x["e"])
    v["NU_BC"] = "; ".join(f"e = {x['e']:g}: {fmt(x.get('nu_bc'), x.get('nu_bc_err'))}" for x in bc) or "n/a"
    vals = [x["nu_bc"] for x in bc if num(x.get("nu_bc"))]
    rising = len(vals) >= 2 and all(b > a for a, b in zip(vals, vals[1:]))
    v["NU_BC_VERDICT"] = verdict(rising, "agrees: rises with e", "differs: not monotone in e" if len(vals) >= 2
                                 else "not measured: fewer than two crossings")
    nc = sorted([x for x in d.get("nu_c", []) if close(x["mu"], 0)], key=lambda x: x["e"])
    v["NU_C"] = "; ".join(f"e = {x['e']:g}: " + (fmt(x.get("nu_c"), x.get("nu_c_err"), 4) if num(x.get("nu_c"))
                                                  else "declined") for x in nc) or "n/a"
    ncv = [x for x in nc if num(x.get("nu_c"))]
    v["NU_C_VERDICT"] = ("not measured (every fit declined)" if not ncv else
                         verdict(all(abs(x["nu_c"] - 0.845) <= 2 * x["nu_c_err"] for x in ncv)))
    v["NU_C_NOTES"] = "\n".join(f"- e = {x['e']:g}: {x.get('note') or 'fitted'}" for x in nc) or "(none)"

    # P(f): where the peak is lost, against xi/xi_el; pooled alongside when measured.
    pooled = {(round(r["nu"], 6), round(r["e"], 6)): r for r in runs(load(out, "main-pooled")) + runs(load(out, "fmax-pooled"))}

    def ratio_txt(r):
        s = f"ν = {r['nu']:g}: f_max = {fmt(r['f_max'], r.get('f_max_err'), 2)}, ξ/ξ_el = {fmt(r.get('xi_ratio'), r.get('xi_ratio_err'))}"
        p = pooled.get((round(r["nu"], 6), round(r["e"], 6)))
        if p is not None:
            s += f" (pooled: {fmt(p.get('xi_ratio'), p.get('xi_ratio_err'))})"
        return s
    for e, rs, key in ((0.75, fmax + [r for r in main if close(r["e"], 0.75)], "75"),
                       (0.25, [r for r in main if close(r["e"], 0.25)], "25")):
        a, b = peak_loss(rs)
        srt = sorted([r for r in rs if num(r.get("f_max"))], key=lambda r: r["nu"])
        if a:
            v["PEAK_" + key] = f"between {ratio_txt(a)} and {ratio_txt(b)}"
        elif srt and all(r["f_max"] == 0 for r in srt):
            v["PEAK_" + key] = f"nowhere: the maximum is at f = 0 already in the most dilute run, {ratio_txt(srt[0])}"
            v["PEAK_" + key + "_RATIO"] = f"≤ {fmt(srt[0].get('xi_ratio'), None)} (no peak in any run)"
        else:
            v["PEAK_" + key] = "not in these runs (the peak stays at f > 0)"
        bc0 = [r for r in srt if kde_peak_bc(out, r) == 0]
        v["PBC0_" + key] = f"{len(bc0)} of {len(srt)}"
        if a or "PEAK_" + key + "_RATIO" not in v:
            v["PEAK_" + key + "_RATIO"] = (f"{fmt(a.get('xi_ratio'), None)}–{fmt(b.get('xi_ratio'), None)}" if a else "n/a")
        if a:
            v["PEAK_" + key + "_NU"] = f"{a['nu']:g}–{b['nu']:g}"
        else:
            v["PEAK_" + key + "_NU"] = "n/a"
    # The same with the raw KDE argmax (no resolution rule): where it first reaches f = 0.
    for e, rs, key in ((0.75, fmax + [r for r in main if close(r["e"], 0.75)], "75"),
                       (0.25, [r for r in main if close(r["e"], 0.25)], "25")):
        rs = sorted(rs, key=lambda r: r["nu"])
        pk = [(r, kde_peak(out, r)) for r in rs]
        pair = next(((a, b) for (a, pa), (b, pb) in zip(pk, pk[1:]) if num(pa) and pa > 0 and pb == 0), None)
        v["PEAK_RAW_" + key] = ("the raw KDE maximum stays at f > 0 in every run" if pair is None else
                                f"the raw KDE maximum reaches f = 0 between ν = {pair[0]['nu']:g} "
                                f"(argmax {kde_peak(out, pair[0]):.3g}, ξ/ξ_el = {fmt(pair[0].get('xi_ratio'), pair[0].get('xi_ratio_err'))}) "
                                f"and ν = {pair[1]['nu']:g} (ξ/ξ_el = {fmt(pair[1].get('xi_ratio'), pair[1].get('xi_ratio_err'))})")
    a, b = peak_loss(fmax + [r for r in main if close(r["e"], 0.75)])
    pa = pooled.get((round(a["nu"], 6), round(a["e"], 6))) if a else None
    pb = pooled.get((round(b["nu"], 6), round(b["e"], 6))) if b else None
    if pa and pb and num(pa.get("xi_ratio")) and num(pb.get("xi_ratio")):
        moves = max(abs(pa["xi_ratio"] - a["xi_ratio"]), abs(pb["xi_ratio"] - b["xi_ratio"]))
        v["POOLED_VERDICT"] = (f"with pooling the loss lies at ξ/ξ_el = {pa['xi_ratio']:.2f}–{pb['xi_ratio']:.2f} "
                               f"(a change of at most {moves:.2f}), so the normalisation over time "
                               + ("does not explain" if pb["xi_ratio"] < THRESHOLD - 0.05 else "may explain")
                               + " the difference from 1.25")
    else:
        v["POOLED_VERDICT"] = "not measured in this run"
    v["FMAX_VERDICT"] = ("no drop in these runs" if a is None else
                         verdict(a["nu"] <= 0.767 and b["nu"] >= 0.766, "agrees", "differs"))
    rows = ["| ν | ξ/ξ_el | f_max (forces) | KDE argmax | KS(P(f), P(f_bc)) | z |", "|---|---|---|---|---|---|"]
    for r in sorted([r for r in main if close(r["e"], 0.75)], key=lambda r: r["nu"]):
        rows.append(f"| {r['nu']:g} | {fmt(r.get('xi_ratio'), r.get('xi_ratio_err'))} | "
                    f"{fmt(r.get('f_max'), r.get('f_max_err'), 2)} | {fmt(kde_peak(out, r), None, 2)} | "
                    f"{fmt(r.get('ks'), None, 2)} | {fmt(r.get('z'), None, 3)} |")
    v["KS_TABLE"] = "\n".join(rows)
    # KS against xi/xi_el over every run of the main grid, in bins of the ratio.
    allr = [r for r in main if num(r.get("ks")) and num(r.get("xi_ratio"))]
    lines = ["| ξ/ξ_el | runs | median KS | largest KS |", "|---|---|---|---|"]
    edges = [0, 1.1, 1.25, 1.5, 2, float("inf")]
    med = {}
    for lo, hi in zip(edges, edges[1:]):
        ks = sorted(r["ks"] for r in allr if lo <= r["xi_ratio"] < hi)
        if ks:
            m = ks[len(ks) // 2] if len(ks) % 2 else (ks[len(ks) // 2 - 1] + ks[len(ks) // 2]) / 2
            med[(lo, hi)] = m
            lines.append(f"| {lo:g}–{hi:g} | {len(ks)} | {m:.3f} | {ks[-1]:.3f} |")
    v["KS_BINS"] = "\n".join(lines)
    below = [r["ks"] for r in allr if r["xi_ratio"] < THRESHOLD]
    above = [r["ks"] for r in allr if r["xi_ratio"] >= THRESHOLD]
    v["KS_SPLIT"] = (f"largest KS below ξ/ξ_el = 1.25: {max(below):.3f} ({len(below)} runs); smallest above: "
                     f"{min(above):.3f} ({len(above)} runs)" if below and above else "n/a")
    ks_thr = 0.1
    e75 = sorted([r for r in main if close(r["e"], 0.75) and num(r.get("ks")) and num(r.get("xi_ratio"))],
                 key=lambda r: r["nu"])
    agree = [r for r in e75 if r["ks"] < ks_thr]
    first_bad = next((r for r in e75 if r["ks"] >= ks_thr), None)
    v["KS_THR"] = f"{ks_thr:g}"
    v["KS_RESULT"] = (f"KS < {ks_thr:g} up to ξ/ξ_el = {max(r['xi_ratio'] for r in agree):.2f}" if agree else
                      f"KS ≥ {ks_thr:g} in every run") + (
        f"; KS ≥ {ks_thr:g} from ν = {first_bad['nu']:g} (ξ/ξ_el = {first_bad['xi_ratio']:.2f})" if first_bad else "")
    v["KS_VERDICT"] = ("agrees" if first_bad is not None and agree and abs(first_bad["xi_ratio"] - THRESHOLD) < 0.15
                       else "differs" if first_bad is not None else "not tested (no disagreement in these runs)")

    # z below nu_bc.
    bcr = [r for r in main if r.get("regime") == "binary-collision" and num(r.get("z"))]
    if bcr:
        zs = [r["z"] for r in bcr]
        v["Z"] = f"{min(zs):.3f}–{max(zs):.3f} over {len(zs)} binary-collision runs (mean {sum(zs) / len(zs):.3f})"
        v["Z_VERDICT"] = verdict(max(abs(z - 1) for z in zs) < 0.1, "agrees (|z − 1| < 0.1)",
                                 "differs (|z − 1| ≥ 0.1 in some runs)")
    else:
        v["Z"], v["Z_VERDICT"] = "n/a", "not measured"

    # dt independence (the figxi inset): largest relative change of xi against the default dt.
    rows = []
    path = os.path.join(fig, "figxi_inset.csv")
    if os.path.exists(path):
        with open(path) as f:
            rows = list(csv.DictReader(f))
    base = {r["nu"]: r for r in rows if close(float(r["dt_factor"]), 1)}
    worst = None
    for r in rows:
        b = base.get(r["nu"])
        if b is None or r is b:
            continue
        x, xe, y, ye = (float(r["xi_over_sigma"]), float(r["xi_over_sigma_err"]), float(b["xi_over_sigma"]),
                        float(b["xi_over_sigma_err"]))
        if all(map(math.isfinite, (x, xe, y, ye))):
            z = (x - y) / math.hypot(xe, ye)
            if worst is None or abs(z) > abs(worst[0]):
                worst = (z, r["nu"], r["dt_factor"], (x - y) / y)
    # The inset as a table, with a weighted straight line in dt through the points of each nu and its
    # value at dt = 0 (an extrapolation: two or three points).
    facs = sorted({float(r["dt_factor"]) for r in rows})
    lines = ["| ν | " + " | ".join(f"ξ/σ at dt × {f:g}" for f in facs) + " | line to dt → 0 | default dt against it |",
             "|---" * (len(facs) + 3) + "|"]
    biases = []
    for nu in sorted({r["nu"] for r in rows}, key=float):
        pts = {float(r["dt_factor"]): r for r in rows if r["nu"] == nu}
        cells = [fmt(float(pts[f]["xi_over_sigma"]), float(pts[f]["xi_over_sigma_err"])) if f in pts else "" for f in facs]
        xy = [(float(r["dt"]), float(r["xi_over_sigma"]), float(r["xi_over_sigma_err"])) for r in pts.values()]
        xy = [t for t in xy if all(map(math.isfinite, t)) and t[2] > 0]
        ext, bias = "n/a", "n/a"
        if len(xy) >= 2:
            w = [1 / t[2] ** 2 for t in xy]
            sw, sx, sy = sum(w), sum(wi * t[0] for wi, t in zip(w, xy)), sum(wi * t[1] for wi, t in zip(w, xy))
            sxx, sxy = sum(wi * t[0] ** 2 for wi, t in zip(w, xy)), sum(wi * t[0] * t[1] for wi, t in zip(w, xy))
            det = sw * sxx - sx ** 2
            a = (sxx * sy - sx * sxy) / det
            ae = math.sqrt(sxx / det)
            ext = fmt(a, ae)
            if 1.0 in pts and math.isfinite(float(pts[1.0]["xi_over_sigma"])):
                b = (float(pts[1.0]["xi_over_sigma"]) - a) / a
                bias = f"{b * 100:+.0f} %"
                biases.append((float(nu), b))
        lines.append(f"| {float(nu):g} | " + " | ".join(cells) + f" | {ext} | {bias} |")
    v["DT_TABLE"] = "\n".join(lines) if rows else "(no inset runs)"
    v["DT_BIAS"] = (", ".join(f"{b * 100:+.0f} % at ν = {nu:g}" for nu, b in biases) or "n/a")
    v["DT"] = ("n/a" if worst is None else
               f"largest change at ν = {float(worst[1]):g}, dt × {worst[2]}: {worst[3] * 100:+.1f} % ({worst[0]:+.1f} combined σ)")
    v["DT_VERDICT"] = "not measured" if worst is None else verdict(abs(worst[0]) < 3, "agrees (within 3σ)", "differs")

    # Delta = 0 and the box of the main grid.
    rs0 = runs(load(out, "delta0.000-eq2"))
    v["XI_EL_D0"] = (fmt(rs0[0]["xi_integral_ratio"] / rs0[0]["sigma"], nan(rs0[0].get("xi_integral_ratio_err")) / rs0[0]["sigma"], 4)
                     if rs0 and num(rs0[0].get("xi_integral_ratio")) else "n/a")
    if main:
        d2 = SIGMA ** 2 + (main[0]["delta"]) ** 2 / 3          # <d^2> of the uniform distribution
        v["BOX"] = f"{math.sqrt(main[0]['N'] * math.pi * d2 / 4 / 0.8) / SIGMA:.0f}"
    else:
        v["BOX"] = "n/a"

    # Friction: at which nu xi(mu) leaves xi(mu = 0) by more than 3 combined standard errors.
    mu0 = {round(r["nu"], 6): r for r in main if close(r["e"], 0)}
    parts = []
    for name in ("mu0.1", "mu0.5"):
        rs = sorted(runs(load(out, name)), key=lambda r: r["nu"])
        same, differ = [], []
        for r in rs:
            b = mu0.get(round(r["nu"], 6))
            if b is None or not all(num(x) for x in (r.get("xi_integral_ratio"), r.get("xi_integral_ratio_err"),
                                                      b.get("xi_integral_ratio"), b.get("xi_integral_ratio_err"))):
                continue
            z = (r["xi_integral_ratio"] - b["xi_integral_ratio"]) / math.hypot(r["xi_integral_ratio_err"],
                                                                              b["xi_integral_ratio_err"])
            (differ if abs(z) > 3 else same).append(f"{r['nu']:g} ({z:+.1f}σ)")
        if rs:
            parts.append(f"μ = {rs[0]['mu']:g}: equal to μ = 0 at ν = {', '.join(same) or 'none'}; "
                         f"different at ν = {', '.join(differ) or 'none'}")
    v["MU"] = "; ".join(parts) or "n/a"
    v["MU_VERDICT"] = "see the figure" if parts else "not measured"

    # --- the tests of the differences (theta0.csv, fdrop.csv, friction.csv, written by `csv`) -------
    def read(name):
        path = os.path.join(fig, name)
        if not os.path.exists(path):
            return []
        with open(path, encoding="utf-8") as f:
            return [{k: (float(x) if re.fullmatch(r"[-+0-9.eE]+|nan|inf|-inf", x or "") else x) for k, x in row.items()}
                    for row in csv.DictReader(f)]
    th = read("theta0.csv")
    net = [r for r in th if r["table"] == "main" and r["regime"] == "network"]
    if net:
        cf, df, cx, dx = (sum(r[k] for r in net) for k in ("chi2_free", "dof_free", "chi2_theta0_fixed",
                                                           "dof_theta0_fixed"))
        dchi = sorted(r["chi2_theta0_fixed"] - r["chi2_free"] for r in net)
        v["THETA0_FIXED"] = (f"over the {len(net)} network-regime runs, χ² = {cf:.1f} for {df:.0f} degrees of freedom "
                             f"with θ0 fitted and {cx:.1f} for {dx:.0f} with θ0 = 0.013 (a0 refitted): "
                             f"Δχ² = {cx - cf:.1f} for {len(net)} fewer parameters; per run Δχ² = "
                             f"{dchi[0]:.1f}–{dchi[-1]:.1f}, above 4 (2σ for one parameter) in "
                             f"{sum(d > 4 for d in dchi)} of {len(net)}")
        pairs = [(r["theta0"] - r["fabric_rotation"], r["theta0_err"]) for r in net if num(r["fabric_rotation"])]
        m, me, n_, chi = weighted_mean(pairs)
        fr = sorted(r["fabric_rotation"] for r in net if num(r["fabric_rotation"]))
        ff = sorted(r["force_fabric_rotation"] for r in net if num(r["force_fabric_rotation"]))
        sr = sorted(r["stress_rotation"] for r in net if num(r["stress_rotation"]))
        v["THETA0_FABRIC"] = (f"the contact-normal fabric Σ n n is rotated from 3π/4 towards the flow by "
                              f"{fr[0]:.3f}–{fr[-1]:.3f} rad in the same runs, and θ0 minus that rotation averages "
                              f"{fmt(m, me, 2)} rad (χ²/dof = {fmt(chi, None, 2)}, {n_} runs); the force-weighted "
                              f"fabric Σ F_n n n ({ff[0]:.3f}–{ff[-1]:.3f}) and the stress ({sr[0]:.3f}–{sr[-1]:.3f}) "
                              f"are nearly on the compressional axis" if fr and ff and sr else "n/a (h5dump missing?)")
        v["THETA0_RUNS"] = "; ".join(f"ν = {r['nu']:g}, e = {r['e']:g}: θ0 = {fmt(r['theta0'], r['theta0_err'], 2)}, "
                                     f"fabric {r['fabric_rotation']:.2f}"
                                     for r in sorted(net, key=lambda r: (r["e"], r["nu"])))
    else:
        v["THETA0_FIXED"] = v["THETA0_FABRIC"] = v["THETA0_RUNS"] = "n/a (no network-regime run with an Eq. 5 fit)"
    base0 = {round(r["nu"], 6): r for r in th if r["table"] == "main" and close(r["e"], 0)}
    win = [(r, base0.get(round(r["nu"], 6))) for r in th if r["table"] == "angle"]
    v["THETA0_WINDOW"] = "; ".join(
        f"ν = {r['nu']:g}: {fmt(r['theta0'], r['theta0_err'], 2)}" + (
            f" (300 frames: {fmt(b['theta0'], b['theta0_err'], 2)})" if b else " (300 frames: no fit)")
        for r, b in sorted(win, key=lambda t: t[0]["nu"])) or "n/a"
    v["E0_ANGLE_N"] = str(len(win))
    v["E0_ANGLE_FRAMES"] = f"{win[0][0]['frames']:.0f}" if win else "n/a"
    dtr = [(r, base0.get(round(r["nu"], 6))) for r in th if r["table"].startswith("dt-")]
    v["THETA0_DT"] = "; ".join(
        f"ν = {r['nu']:g}, dt × {r['dt'] / b['dt']:.2g}: {fmt(r['theta0'], r['theta0_err'], 2)} "
        f"(× 1: {fmt(b['theta0'], b['theta0_err'], 2)})" for r, b in sorted(dtr, key=lambda t: (t[0]["nu"], t[0]["dt"]))
        if b) or "n/a"

    fd = read("fdrop.csv")
    lines, drops = [], []
    for variant in dict.fromkeys(r["variant"] for r in fd):
        rs = [dict(r) for r in fd if r["variant"] == variant]
        a, b = drop_bracket(rs)
        if a is None:
            drops.append(f"{variant} (N = {rs[0]['N']:.0f}, dt = {rs[0]['dt']:.3g}): no drop within ν = "
                         f"{min(r['nu'] for r in rs):g}–{max(r['nu'] for r in rs):g}")
        else:
            drops.append(f"{variant} (N = {a['N']:.0f}, dt = {a['dt']:.3g}): between ν = {a['nu']:g} "
                         f"(f_max = {fmt(a['f_max'], a['f_max_err'], 2)}, ξ/ξ_el = {fmt(a['xi_ratio'], a['xi_ratio_err'])}, "
                         f"z = {a['z']:.2f}) and {b['nu']:g} (f_max = {fmt(b['f_max'], b['f_max_err'], 2)}, "
                         f"ξ/ξ_el = {fmt(b['xi_ratio'], b['xi_ratio_err'])}, z = {b['z']:.2f})")
    v["FDROP"] = "; ".join(drops) or "n/a"
    brackets = {}
    for variant in dict.fromkeys(r["variant"] for r in fd):
        a, b = drop_bracket([dict(r) for r in fd if r["variant"] == variant])
        brackets[variant] = (a["nu"], b["nu"]) if a else None
    base_b = brackets.get("default")
    top = {k: max(r["nu"] for r in fd if r["variant"] == k) for k in brackets}
    desc = [f"{k}: " + (f"ν = {x[0]:g}–{x[1]:g}" if x else f"none up to ν = {top[k]:g}")
            for k, x in brackets.items() if k != "default"]
    if base_b and desc:
        says = []
        lo, hi = base_b
        for k, word in (("dt x 2", "twice the time step"), ("dt x 0.5", "half the time step")):
            if k not in brackets:
                continue
            x = brackets[k]
            if x and x[1] <= lo + 1e-9:
                says.append(f"{word} moves it down in ν")
            elif (x and x[0] >= hi - 1e-9) or (not x and top[k] >= hi - 1e-9):
                says.append(f"{word} moves it up in ν")
            else:
                says.append(f"{word} leaves it in the default's bracket")
        if "N x 2" in brackets:
            x = brackets["N x 2"]
            says.append("twice the grains " + ("leaves it within one run of the default's bracket"
                                               if x and abs(x[0] - lo) <= 0.0051 else "moves it"))
        v["FDROP_VERDICT"] = (f"Where f_max becomes consistent with 0 (default: ν = {lo:g}–{hi:g}): "
                              + "; ".join(desc) + ". So " + ", ".join(says) + ".")
    else:
        v["FDROP_VERDICT"] = "(the tests were not run, or the default has no drop in its range)"
    nus = sorted({r["nu"] for r in fd if r["variant"] != "default"})
    variants = list(dict.fromkeys(r["variant"] for r in fd))
    lines = ["| ν | " + " | ".join(f"f_max, {x}" for x in variants) + " |", "|---" * (len(variants) + 1) + "|"]
    for nu in nus:
        cells = []
        for x in variants:
            m = [r for r in fd if r["variant"] == x and close(r["nu"], nu)]
            cells.append(f"{fmt(m[0]['f_max'], m[0]['f_max_err'], 2)} (ξ/ξ_el {fmt(m[0]['xi_ratio'], None, 3)})" if m else "")
        lines.append(f"| {nu:g} | " + " | ".join(cells) + " |")
    v["FDROP_TABLE"] = "\n".join(lines) if nus else "(no f_max test runs)"
    bc75 = [x for x in d.get("nu_bc", []) if close(x["e"], 0.75) and close(x["mu"], 0)]
    v["NU_BC_75"] = fmt(bc75[0].get("nu_bc"), bc75[0].get("nu_bc_err")) if bc75 else "n/a"

    fr = read("friction.csv")
    parts, zs = [], []
    base_mu = [r for r in fr if close(r["mu"], 0) and close(r["e_t"], 0)]
    b_mean = sum(r["xi_over_sigma"] for r in base_mu) / len(base_mu) if base_mu else float("nan")
    for mu in sorted({r["mu"] for r in fr}):
        rs = [r for r in fr if close(r["mu"], mu) and close(r["e_t"], 0)]
        if not rs:
            continue
        xs = [r["xi_over_sigma"] for r in rs]
        mean = sum(xs) / len(xs)
        sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else float("nan")
        boot = sum(r["xi_over_sigma_err"] for r in rs) / len(rs)
        parts.append(f"μ = {mu:g}: ξ/σ = " + ", ".join(f"{x:.3f}" for x in xs) + f" over {len(xs)} seeds "
                     f"(seed-to-seed sd {fmt(sd, None, 2)}, bootstrap error {boot:.2g}"
                     + ("" if close(mu, 0) or not num(b_mean) else f"; {100 * (mean / b_mean - 1):+.0f} % on μ = 0")
                     + ")")
        zs.append(f"μ = {mu:g}: z = {sum(r['z'] for r in rs) / len(rs):.3f}, mean cluster "
                  f"{sum(r['cluster_mean'] for r in rs) / len(rs):.2f} grains, in contact "
                  f"{100 * sum(r['contacting_fraction'] for r in rs) / len(rs):.2f} %")
    v["FRICTION_SEEDS"] = "; ".join(parts) or "n/a"
    verdict_f, sig = [], []
    for mu in sorted({r["mu"] for r in fr if r["mu"] > 0}):
        rs = sorted([r for r in fr if close(r["mu"], mu) and close(r["e_t"], 0)], key=lambda r: r["seed"])
        diffs = [r["xi_over_sigma"] - b["xi_over_sigma"] for r in rs for b in base_mu if close(b["seed"], r["seed"])]
        if len(diffs) >= 2:
            m = sum(diffs) / len(diffs)
            sd = math.sqrt(sum((x - m) ** 2 for x in diffs) / (len(diffs) - 1))
            sig.append(sd > 0 and abs(m) > 3 * sd / math.sqrt(len(diffs)))
            verdict_f.append(f"μ = {mu:g} − μ = 0, seed by seed: {m:+.3f} ± {sd / math.sqrt(len(diffs)):.3f} "
                             f"(mean ± its error from the seed-to-seed spread, {len(diffs)} seeds; the same sign "
                             f"in {max(sum(x > 0 for x in diffs), sum(x < 0 for x in diffs))} of {len(diffs)})")
    v["FRICTION_VERDICT"] = ((("The difference is real (beyond 3 errors of the seed-to-seed spread): " if all(sig)
                               else "Not beyond 3 errors of the seed-to-seed spread for every μ: ")
                              + "; ".join(verdict_f) + ".") if verdict_f else "")
    v["FRICTION_Z"] = "; ".join(zs) or "n/a"
    et = [r for r in fr if not close(r["e_t"], 0)]
    v["FRICTION_ET"] = "; ".join(
        f"μ = {r['mu']:g}, e_t = {r['e_t']:g}: ξ/σ = {fmt(r['xi_over_sigma'], r['xi_over_sigma_err'])}, z = {r['z']:.3f}"
        for r in et) or "n/a"
    v["FRICTION_NU"] = f"{fr[0]['nu']:g}" if fr else "n/a"
    inside = []
    for r in et:
        xs = [b["xi_over_sigma"] for b in fr if close(b["mu"], r["mu"]) and close(b["e_t"], 0)]
        if xs:
            # Within two of its own bootstrap errors of the e_t = 0 seeds' range: one run is not
            # "outside" a three-seed range by less than its own error.
            tol = 2 * r["xi_over_sigma_err"]
            inside.append((min(xs) - tol <= r["xi_over_sigma"] <= max(xs) + tol,
                           all(r["xi_over_sigma"] > b["xi_over_sigma"] for b in base_mu)))
    v["FRICTION_ET_VERDICT"] = (
        "n/a" if not inside else
        "each within 2 of its errors of the range of the e_t = 0 seeds at its μ" + (", above every μ = 0 seed" if all(
            b for _, b in inside) else "") + ": e_t does not explain the difference" if all(a for a, _ in inside) else
        "beyond 2 errors of the range of the e_t = 0 seeds at some μ: e_t changes ξ here (see friction.csv)")

    v["FIGURE_NOTE"] = ("" if opts.get("have_figure") == "1" else
                        "\n> **Note**: this page was made with a `grancorr-analyze` without the `figure` subcommand: "
                        "the multi-run figures are missing; their tables are there.\n")
    v["TIMEAVG_NOTE"] = ("" if opts.get("have_timeavg") == "1" else
                         " (the pooled normalisation was not available in this build: its columns are n/a)")

    with open(template) as f:
        text = f.read()

    def sub(m):
        key = m.group(1)
        if key not in v:
            raise SystemExit(f"tables.py page: {template}: placeholder @{key}@ has no value")
        return v[key]
    text = re.sub(r"@([A-Z0-9_a-z]+)@", sub, text)
    left = re.findall(r"@[A-Za-z0-9_]+@", text)
    if left:
        raise SystemExit(f"tables.py page: placeholders left unfilled: {' '.join(sorted(set(left)))}")
    with open(dest + ".tmp", "w") as f:
        f.write(text)
    os.replace(dest + ".tmp", dest)


def main(argv):
    if len(argv) < 2:
        raise SystemExit(__doc__)
    cmd, args = argv[1], argv[2:]
    if cmd == "dt-plan":
        dt_plan(*args)
    elif cmd == "dt-of":
        dt_of(*args)
    elif cmd == "pdf-runs":
        pdf_runs(*args)
    elif cmd == "select":
        select(*args)
    elif cmd == "xi-el-sigma":
        a, _, s = xi_el(args[0])
        print(f"{a / s:.4f}")
    elif cmd == "xi-el-length":
        a, _, _ = xi_el(args[0])
        print(f"{a:.6g}")
    elif cmd == "csv":
        os.makedirs(args[1], exist_ok=True)
        make_csv(args[0], args[1])
    elif cmd == "page":
        out, template, dest = args[:3]
        opts = {}
        rest = args[3:]
        for k, val in zip(rest[::2], rest[1::2]):
            opts[k.lstrip("-").replace("-", "_")] = val
        page(out, template, dest, opts)
    else:
        raise SystemExit(f"tables.py: unknown command {cmd!r}\n{__doc__}")


if __name__ == "__main__":
    main(sys.argv)
