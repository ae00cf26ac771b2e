#!/usr/bin/env python3
"""Bounded, deterministic fuzz of the line of action fitted from the rotations (issue 12).

Python >= 3.11 (tomllib), numpy. Not part of the build or CI.

Each run draws a forward case (two vehicles rigid3d or planar, or one vehicle
into a `kind = "fixed"` object as vehicle 1 or 2; random masses, inertias,
headings, speeds, impact laws and contact points: front/side/rear corners,
far off-centre, near the CG, high or low z), lets `precrash forward
--write-case` write a reconstructable case with truth (noise, sometimes
--impulse-sigma, --free-heading, --evidence), then takes the contact point
of one or both vehicles away:

  none      `contact` removed (the line fitted from the rotations, unbounded)
  box-in    `contact = { min, max }` containing the true point
  box-out   a box the true line of action does not cross
  outline   `length`/`width` of a plausible outline (contact removed)
  yaw-only  besides: `angular_velocity = [yaw]`, one sigma

and runs `precrash reconstruct OUT --json` (some with --no-profile, a few with
--mc 200 --seed 1). Every run is checked:

  * exit code vs status (0 <=> converged <=> trustworthy; 1 otherwise; 2 bad
    input only), no panic, no timeout, no NaN/Infinity token in the JSON, no
    null where a converged answer claims a number;
  * converged: energy_dissipated >= 0 (where present), restitution in [0, 1]
    (where present), estimates within their bounds, each fitted line crosses
    its region (own geometry, tol 1e-6 m), truth speeds in ci95 (coverage
    counted), truth line in the plan_offset ci95 and the foot ci95 (coverage
    counted; also the distance of the true r from the fitted 3-D line);
  * a box the true line does not cross must end in an active line
    constraint or a non-converged status, else the offset must miss the
    truth by less than 4 sigma (otherwise "confident and wrong").

The truth line is computed from the forward model's own output:
S_i (body) = m (v'_body - v e_x), L = J omega' (body), plan offset
L_z / |S_h|, foot S x L / |S|^2 (docs/inverse.md).

Failures are kept (case + JSON + stderr + command) in --keep (default
/tmp/fuzz-lines-findings). Usage:

  python3 tests/data/fuzz_lines.py --bin target/release/precrash [--runs 200] [--seed 12]
"""
import argparse
import copy
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
import tomllib

import numpy as np

TIMEOUT = 60


# ---------------------------------------------------------------- TOML out
def tv(v):
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(tv(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {tv(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def dumps(d):
    out = []

    def table(t, name):
        subs = []
        for k, v in t.items():
            if isinstance(v, dict) and any(isinstance(x, dict) for x in v.values()):
                subs.append((k, v))
            elif isinstance(v, list) and v and isinstance(v[0], dict):
                subs.append((k, v))
            elif isinstance(v, dict) and name == "":
                subs.append((k, v))
            else:
                out.append(f"{k} = {tv(v)}")
        for k, v in subs:
            full = f"{name}.{k}" if name else k
            if isinstance(v, list):
                for item in v:
                    out.append(f"\n[[{full}]]")
                    table(item, full)
            else:
                out.append(f"\n[{full}]")
                table(v, full)

    table(d, "")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- runner
def run(args, timeout=TIMEOUT):
    t0 = time.time()
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


class NonFinite(Exception):
    pass


def strict_json(s):
    def bad(tok):
        raise NonFinite(tok)
    return json.loads(s, parse_constant=bad)


# ---------------------------------------------------------------- draws
def body(rng, kind):
    if kind == "car":
        m = rng.uniform(700, 2800)
        L = round(4.4 * (m / 1500) ** (1 / 3), 2)
        W = round(rng.uniform(1.6, 2.0), 2)
    elif kind == "van":
        m = rng.uniform(2500, 9000)
        L, W = round(rng.uniform(5.5, 8.0), 2), 2.3
    elif kind == "truck":
        m = rng.uniform(15000, 40000)
        L, W = round(rng.uniform(10, 16.5), 2), 2.55
    else:  # motorcycle with rider
        m = rng.uniform(200, 400)
        L, W = 2.2, 0.8
    f = rng.uniform(0.7, 1.4)  # inertia varies about the box formula
    inertia = [f * m * (W * W + 1.5 ** 2) / 12, f * m * (L * L + 1.5 ** 2) / 12,
               f * m * (L * L + W * W) / 12]
    return round(m, 1), L, W, [round(x, 2) for x in inertia]


def contact_point(rng, L, W, where):
    z = round(rng.choice([rng.uniform(-0.3, 0.3), rng.uniform(-0.6, -0.3), rng.uniform(0.4, 0.9)]), 3)
    if where == "front":
        return [round(L / 2, 3), round(rng.uniform(-1, 1) * W / 2, 3), z]
    if where == "rear":
        return [round(-L / 2, 3), round(rng.uniform(-1, 1) * W / 2, 3), z]
    if where == "side":
        return [round(rng.uniform(-0.45, 0.45) * L, 3), round(rng.choice([-1, 1]) * W / 2, 3), z]
    if where == "corner":
        return [round(rng.choice([-1, 1]) * L / 2, 3), round(rng.choice([-1, 1]) * W / 2, 3), z]
    if where == "near-cg":
        return [round(rng.uniform(-0.1, 0.1), 3), round(rng.uniform(-0.1, 0.1), 3), round(rng.uniform(-0.1, 0.1), 3)]
    # far off-centre: beyond the outline (a trailer, an overhang, a mirror)
    return [round(rng.uniform(0.5, 0.7) * L * rng.choice([-1, 1]), 3),
            round(rng.uniform(0.6, 1.2) * W * rng.choice([-1, 1]), 3), z]


def draw_forward(rng, idx):
    shape = rng.choice(["two", "two", "two", "planar", "planar", "fixed2", "fixed1"])
    model = "planar" if shape == "planar" else "rigid3d"
    kinds = [rng.choice(["car", "car", "car", "van", "truck", "moto"]) for _ in range(2)]
    if shape == "fixed2":
        kinds[1] = "fixed"
    if shape == "fixed1":
        kinds[0] = "fixed"
    h = [round(rng.uniform(-180, 180), 2), 0.0]
    layout = rng.choice(["head-on", "oblique", "side", "rear"])
    if layout == "side":
        h[1] = h[0] + rng.choice([-90, 90]) + rng.uniform(-30, 30)
    elif layout == "rear":
        h[1] = h[0] + rng.uniform(-20, 20)
    else:
        h[1] = h[0] + 180 + rng.uniform(-60, 60) * (0.15 if layout == "head-on" else 1)
    h[1] = round((h[1] + 180) % 360 - 180, 2)
    vs, info = [], {"shape": shape, "model": model, "kinds": kinds, "layout": layout}
    dims = []
    for i in range(2):
        if kinds[i] == "fixed":
            vs.append({"label": rng.choice(["Wall", "Pole", "Pier"]), "kind": "fixed",
                       "width": round(rng.uniform(0.3, 20), 2)})
            dims.append(None)
            continue
        m, L, W, inertia = body(rng, kinds[i])
        where = rng.choice(["front", "front", "side", "rear", "corner", "near-cg", "far"])
        if layout == "side" and i == 1:
            where = rng.choice(["side", "side", "far", "near-cg"])
        if layout == "rear":
            where = ["front", "rear"][i] if rng.random() < 0.8 else where
        sp = rng.uniform(3, 35) if kinds[i] != "truck" else rng.uniform(3, 25)
        if layout == "rear" and i == 1 and kinds[0] != "fixed":
            sp = rng.uniform(0, 0.8) * vs[0]["speed"]
        vs.append({"label": f"{kinds[i]}{i + 1}", "mass": m, "inertia": inertia, "speed": round(sp, 3),
                   "heading": h[i], "contact": contact_point(rng, L, W, where)})
        dims.append((L, W))
        info[f"where{i}"] = where
    info["dims"] = dims
    imp = {}
    car = 1 if shape == "fixed1" else 0
    if shape.startswith("fixed"):
        # n from vehicle 1 into vehicle 2: the car's course (into the object) or its reverse
        hc = h[car]
        imp["normal"] = round(hc + rng.uniform(-40, 40) + (180 if shape == "fixed1" else 0), 2)
    elif rng.random() < 0.6:
        imp["normal"] = round(h[0] + rng.uniform(-30, 30), 2)
    if model == "planar":
        imp["restitution"] = round(rng.choice([0.0, 0.1, 0.3]), 2)
        imp["impulse_ratio_of_critical"] = round(rng.choice([0.0, 0.5, 0.9, 1.0]), 2)
    else:
        imp["restitution"] = round(rng.choice([0.0, 0.1, 0.3, 0.6]), 2)
        imp["theta"] = math.inf if rng.random() < 0.1 else round(rng.choice([-1, 1]) * rng.uniform(1.2, 15), 3)
        imp["theta_b"] = round(rng.choice([0.0, rng.uniform(-0.5, 0.5)]), 3)
    d = {"name": f"loa-fuzz-{idx}", "description": f"fuzz_lines {shape} {kinds} {layout}",
         "model": model, "impact": imp, "vehicles": vs}
    return d, info


# ---------------------------------------------------------------- geometry
def truth_lines(fj, case):
    """Per vehicle (None for fixed): S_i body, L body, r, plan offset, foot."""
    res = []
    for i, (v, fv) in enumerate(zip(case["vehicles"], fj["vehicles"])):
        if v.get("kind") == "fixed":
            res.append(None)
            continue
        m = float(v["mass"])
        J = np.array(v["inertia"], float)
        vb = np.array((fv["velocity_after_body"] + [0.0, 0.0, 0.0])[:3], float)
        s = m * (vb - np.array([fv["speed_before"], 0.0, 0.0]))
        w = fv.get("angular_velocity_after")
        w = np.array((w + [0.0, 0.0, 0.0])[:3] if len(w) < 3 else w, float) if w else np.zeros(3)
        if len(fv.get("angular_velocity_after") or []) == 1:
            w = np.array([0.0, 0.0, fv["angular_velocity_after"][0]])
        r = np.array(v["contact"], float)
        if case["model"] == "planar":
            s[2] = 0.0
            r = np.array([r[0], r[1], 0.0])
        Lv = J * w
        # self-check of the frames read: the forward model's J w' is r x S_i
        lr = np.cross(r, s)
        if case["model"] == "planar":
            Lv = np.array([0.0, 0.0, J[2] * w[2]])
            lr = np.array([0.0, 0.0, lr[2]])
        mis = float(np.linalg.norm(Lv - lr) / max(1.0, np.linalg.norm(lr)))
        sh = math.hypot(s[0], s[1])
        res.append({"S": s, "L": Lv, "r": r, "Lr": np.cross(r, s),
                    "plan_offset": Lv[2] / sh if sh > 0 else None, "frame_mismatch": mis,
                    "foot": np.cross(s, Lv) / s.dot(s) if s.dot(s) > 0 else None})
    return res


def plan_line_crosses_rect(p0, u, lo, hi, tol=1e-6):
    """2-D line p0 + t u crosses the rectangle [lo, hi] (slab test)."""
    t0, t1 = -math.inf, math.inf
    for k in range(2):
        if abs(u[k]) < 1e-15:
            if p0[k] < lo[k] - tol or p0[k] > hi[k] + tol:
                return False
        else:
            a, b = (lo[k] - tol - p0[k]) / u[k], (hi[k] + tol - p0[k]) / u[k]
            t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 <= t1


def line_crosses_box(p0, u, lo, hi, tol=1e-6):
    t0, t1 = -math.inf, math.inf
    for k in range(3):
        if abs(u[k]) < 1e-15:
            if p0[k] < lo[k] - tol or p0[k] > hi[k] + tol:
                return False
        else:
            a, b = (lo[k] - tol - p0[k]) / u[k], (hi[k] + tol - p0[k]) / u[k]
            t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return t0 <= t1


def plan_point(offset, u):
    """A point of the plan-view line at signed offset (CG left of the line
    looking along u positive): the CG's foot is -offset * left normal."""
    uh = np.array(u[:2], float)
    uh = uh / np.linalg.norm(uh)
    left = np.array([-uh[1], uh[0]])
    return -offset * left, uh


# ---------------------------------------------------------------- mutations
def rm_contact(v):
    v.pop("contact", None)


def box_in(rng, v, t):
    r = t["r"]
    ext = [rng.uniform(0.02, 0.6) for _ in range(3)]
    lo = [round(r[k] - rng.uniform(0, 1) * ext[k], 3) for k in range(3)]
    hi = [round(lo[k] + 2 * ext[k] + 1e-3, 3) for k in range(3)]
    hi = [max(hi[k], round(r[k] + 1e-3, 3)) for k in range(3)]
    v["contact"] = {"min": lo, "max": hi}
    return lo, hi


def box_out(rng, v, t, planar):
    """A box the true line of action does not cross (shifted across the line)."""
    r, s = t["r"], t["S"]
    u = s / np.linalg.norm(s)
    uh = np.array([u[0], u[1], 0.0])
    if np.linalg.norm(uh) < 1e-6:
        return None
    uh /= np.linalg.norm(uh)
    left = np.array([-uh[1], uh[0], 0.0])
    for _ in range(20):
        ext = np.array([rng.uniform(0.02, 0.4) for _ in range(3)])
        shift = rng.choice([-1, 1]) * rng.uniform(0.15, 1.5)
        c = r + left * (shift + math.copysign(np.linalg.norm(ext) * 1.05, shift))
        lo = [round(c[k] - ext[k], 3) for k in range(3)]
        hi = [round(c[k] + ext[k], 3) for k in range(3)]
        hit3 = line_crosses_box(r, u, lo, hi, tol=0.0)
        hit2 = plan_line_crosses_rect(r[:2], u[:2], lo[:2], hi[:2], tol=0.0)
        if not hit3 and not hit2:
            v["contact"] = {"min": lo, "max": hi}
            return lo, hi, float(shift)
    return None


def outline(rng, v, dims, t):
    L, W = dims
    k = rng.choice(["plausible", "plausible", "plausible", "tight"])
    if k == "tight":
        L, W = L * rng.uniform(0.3, 0.8), W * rng.uniform(0.3, 0.8)
    else:
        L, W = L * rng.uniform(1.0, 1.1), W * rng.uniform(1.0, 1.1)
    v["length"], v["width"] = round(L, 2), round(W, 2)
    lo, hi = [-v["length"] / 2, -v["width"] / 2], [v["length"] / 2, v["width"] / 2]
    return k, lo, hi


def yaw_only(v):
    a = v.get("after")
    if not a or "angular_velocity" not in a:
        return False
    w = a["angular_velocity"]
    if len(w) == 3:
        a["angular_velocity"] = [w[2]]
        s = a["angular_velocity_sigma"]
        a["angular_velocity_sigma"] = s[2] if isinstance(s, list) else s
        return True
    return False


# ---------------------------------------------------------------- checks
def finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def est_ok(e):
    """An estimate dict claims numbers: value, and sigma/ci95 where estimated."""
    bad = []
    if not finite(e.get("value")):
        bad.append(f"value {e.get('value')}")
    if e.get("estimated"):
        ci = e.get("ci95")
        if ci is None or not all(finite(x) for x in ci):
            bad.append(f"ci95 {ci}")
    return bad


def in_ci(e, t, tol=1e-9):
    ci = e.get("ci95")
    if ci is None or not all(finite(x) for x in ci):
        return None
    return ci[0] - tol <= t <= ci[1] + tol


def zscore(e, t):
    s = e.get("sigma")
    if finite(s) and s > 0 and finite(e.get("value")):
        return (e["value"] - t) / s
    ci = e.get("ci95")
    if ci and all(finite(x) for x in ci) and ci[1] > ci[0]:
        return (e["value"] - t) / ((ci[1] - ci[0]) / 3.92)
    return None


def check(out, case, info, truth):
    """-> list of (class, detail), coverage dict updates {key: [hits...]}."""
    v, cov = [], {}
    conv = out.get("status") == "converged"
    if not conv:
        return v, cov
    ed = out.get("energy_dissipated")
    if ed is not None and (not finite(ed) or ed < -1e-6 * max(1.0, abs(ed))):
        v.append(("energy-gained", f"energy_dissipated {ed}"))
    e = out.get("restitution")
    if e is not None and (not finite(e) or e < -1e-6 or e > 1 + 1e-6):
        v.append(("restitution-out-of-range", f"restitution {e}"))
    if not finite(out.get("chi2")):
        v.append(("nonfinite-claimed", f"chi2 {out.get('chi2')}"))
    active_lines = [c for c in out.get("active_constraints") or [] if "line of action" in c]
    chi2, dof = out.get("chi2"), out.get("dof")
    if finite(chi2) and dof is not None and dof <= 0 and chi2 > 9.0:
        v.append(("converged-chi2-large-at-dof0",
                  f"chi2 {chi2:.4g} with dof {dof} reported converged ('{out.get('status_detail')}'); "
                  f"active {out.get('active_constraints')}; worst residual "
                  + max(((r['key'], round(r['normalized'], 2)) for r in out.get('residuals', [])),
                        key=lambda kv: abs(kv[1]), default=('-', 0)).__repr__()))
    for i, veh in enumerate(out["vehicles"]):
        if veh.get("kind") == "fixed":
            continue
        s = veh["speed"]
        bad = est_ok(s)
        if bad:
            v.append(("null-where-number-claimed", f"speed {i + 1}: {bad}"))
            continue
        if not s.get("estimated"):
            continue
        b = case["vehicles"][i]["speed"]
        if isinstance(b, dict) and "min" in b:
            if s["value"] < b["min"] - 1e-6 or s["value"] > b["max"] + 1e-6:
                v.append(("estimate-outside-bounds", f"speed {i + 1} {s['value']} vs [{b['min']}, {b['max']}]"))
        t = info["truth_speeds"][i]
        hit = in_ci(s, t)
        cov.setdefault("speed", []).append(hit)
        if active_lines:
            cov.setdefault("speed (line constraint active)", []).append(hit)
        z = zscore(s, t)
        if z is not None and abs(z) > 4:
            v.append(("speed-truth-beyond-4-sigma",
                      f"speed {i + 1}: {s['value']:.4f} (sigma {s.get('sigma')}, ci95 {s['ci95']}, {s.get('ci_method')}), "
                      f"truth {t:.4f}, z {z:+.1f}; chi2 {out['chi2']:.3f}/{out['dof']}"))
    for ln in out.get("lines_of_action") or []:
        i = ln["vehicle"] - 1
        t = truth[i]
        po = ln.get("plan_offset")
        u = np.array(ln.get("direction_body") or [math.nan] * 3, float)
        if po is None or not np.all(np.isfinite(u)):
            v.append(("null-where-number-claimed", f"line {i + 1}: plan_offset {po} direction {ln.get('direction_body')}"))
            continue
        bad = est_ok(po)
        if bad:
            v.append(("null-where-number-claimed", f"line {i + 1} plan_offset: {bad}"))
            continue
        # the reported direction vs the truth's
        ang = math.degrees(math.acos(max(-1.0, min(1.0, float(u.dot(t["S"]) / np.linalg.norm(t["S"]))))))
        to = t["plan_offset"]
        hit = in_ci(po, to)
        key = f"line-{ln['form']}-plan_offset"
        cov.setdefault(key, []).append(hit)
        z = zscore(po, to)
        reg = info["regions"].get(i)
        active = [c for c in out.get("active_constraints") or [] if f"line of action of {ln['label']} " in c]
        if active:
            cov.setdefault(key + " (its region active)", []).append(hit)
            if hit is False and not po.get("at_bound"):
                cov.setdefault("line at active region, ci95 misses truth, at_bound false", []).append(False)
        crosses = info["truth_crosses"].get(i, {}).get(ln["form"])
        if z is not None and abs(z) > 4:
            if crosses is None:
                cls = "line-truth-beyond-4-sigma"
            elif crosses:
                cls = ("line-held-at-region-edge-overconfident" if active
                       else "line-truth-beyond-4-sigma-region-contains-truth")
            else:
                cls = ("line-held-by-region-excluding-truth-converged-tight" if active
                       else "region-excluding-truth-confident-wrong-no-active")
            v.append((cls, f"vehicle {i + 1} ({ln['form']}): plan_offset {po['value']:.4f} ± {po.get('sigma')}, "
                           f"ci95 {po['ci95']}, truth {to:.4f}, z {z:+.1f}; direction off truth {ang:.2f}°; region {reg}; "
                           f"active {active}; at_bound {po.get('at_bound')}; true line crosses region {crosses}; "
                           f"chi2 {out['chi2']:.3f}/{out['dof']}"))
        # region holds
        if reg and reg[0] in ("box-in", "box-out", "outline"):
            lo, hi = reg[-2], reg[-1]
            if ln["form"] == "full" and ln.get("foot") and reg[0] != "outline":
                foot = np.array([f["value"] for f in ln["foot"]], float)
                ok = line_crosses_box(foot, u, lo, hi, tol=1e-6)
            else:
                p0, uh = plan_point(po["value"], u)
                ok = plan_line_crosses_rect(p0, uh, lo[:2], hi[:2], tol=1e-6)
            if not ok:
                v.append(("region-violated", f"vehicle {i + 1} ({ln['form']}) line does not cross its {reg[0]} "
                                             f"{lo}..{hi}: plan_offset {po['value']:.5f}, direction {u.round(5).tolist()}"))
        if ln["form"] == "full":
            foot = ln.get("foot")
            if not foot or any(est_ok(f) for f in foot):
                v.append(("null-where-number-claimed", f"line {i + 1} foot {foot}"))
                continue
            fv = np.array([f["value"] for f in foot], float)
            tf = t["foot"]
            hits = [in_ci(f, tf[k]) for k, f in enumerate(foot)]
            cov.setdefault("line-full-foot", []).extend(hits)
            # distance of the true contact point from the fitted 3-D line
            d = np.linalg.norm(np.cross(t["r"] - fv, u))
            sig = max(f.get("sigma") or 0.0 for f in foot)
            zf = [zscore(f, tf[k]) for k, f in enumerate(foot)]
            zmax = max((abs(x) for x in zf if x is not None), default=0.0)
            info.setdefault("dist", []).append((d, sig))
            if zmax > 4 and not any("line-truth" in c or "confident" in c for c, _ in v):
                v.append(("foot-truth-beyond-4-sigma",
                          f"vehicle {i + 1}: foot {fv.round(4).tolist()} (sigma {[f.get('sigma') for f in foot]}), "
                          f"truth {np.round(tf, 4).tolist()}, max z {zmax:.1f}; true r {t['r'].tolist()} at {d:.3f} m "
                          f"from the fitted line; region {reg}; chi2 {out['chi2']:.3f}/{out['dof']}"))
    return v, cov


def json_claims(out):
    """Exit-independent JSON sanity: statuses, exit code, trustworthy."""
    return []


# ---------------------------------------------------------------- main
STATUSES = {"converged", "not identifiable", "limited by a bound", "model rejected", "infeasible",
            "iteration limit", "constraint violated", "numerical failure"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/precrash")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--work", default="/tmp/fuzz-lines-work")
    ap.add_argument("--keep", default="/tmp/fuzz-lines-findings")
    ap.add_argument("--mc-runs", type=int, default=6, help="how many runs also get --mc 200 --seed 1")
    ap.add_argument("--budget-s", type=float, default=1500.0, help="stop starting runs after this wall time")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    for d in (a.work, a.keep):
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
    t0 = time.time()
    statuses, by_shape, coverage, failures, notes = {}, {}, {}, [], []
    dists = []
    runs, idx, mcs = 0, 0, 0
    mc_every = max(1, a.runs // max(1, a.mc_runs))
    while runs < a.runs and time.time() - t0 < a.budget_s:
        idx += 1
        fwd, info = draw_forward(rng, idx)
        fpath = os.path.join(a.work, f"f{idx:03d}.toml")
        with open(fpath, "w") as f:
            f.write(dumps(fwd))
        rc, so, se, _ = run([a.bin, "forward", fpath, "--json"])
        if rc != 0:
            if rc == 101 or "panicked" in se:
                failures.append(("panic-forward", se.strip()[-300:], fpath, "forward"))
            notes.append(f"forward {os.path.basename(fpath)} rc={rc}: {se.strip().splitlines()[-1][:160] if se.strip() else ''}")
            continue
        fj = json.loads(so)
        ed = fj.get("energy_dissipated")
        if ed is not None and ed < 0:
            notes.append(f"forward {os.path.basename(fpath)}: impact law gains energy ({ed:.4g} J); draw skipped")
            continue
        truth = truth_lines(fj, fwd)
        if any(t is not None and (t["plan_offset"] is None or np.linalg.norm(t["S"]) < 1.0) for t in truth):
            notes.append(f"forward {os.path.basename(fpath)}: no horizontal impulse; skipped")
            continue
        for i, t in enumerate(truth):
            if t is not None and t["frame_mismatch"] > 1e-6:
                notes.append(f"forward {os.path.basename(fpath)}: vehicle {i + 1} J w' differs from r x S_i by "
                             f"{t['frame_mismatch']:.3g} (relative): truth line read wrongly?")
        seed = rng.randrange(1 << 30)
        noise = rng.choice([0.02, 0.05, 0.05, 0.1])
        wpath = os.path.join(a.work, f"w{idx:03d}.toml")
        cmd = [a.bin, "forward", fpath, "--write-case", wpath, "--noise", str(noise), "--seed", str(seed), "--force"]
        movable = [i for i in range(2) if fwd["vehicles"][i].get("kind") != "fixed"]
        if rng.random() < 0.25:
            cmd += ["--free-heading", str(rng.choice(movable) + 1), "--heading-window", str(rng.choice([20, 60, 120]))]
        if rng.random() < 0.3:
            cmd += ["--impulse-sigma", str(round(0.02 * fj["impulse"]["magnitude"], 3))]
        if rng.random() < 0.3:
            cmd += ["--speed-bounds", rng.choice(["0,60", "0,45", "1,80"])]
        ev = rng.choice(["", "", "", "", "edr", "runout,rotation", "departure", "ees"])
        if ev:
            cmd += ["--evidence", ev]
        rc, so, se, _ = run(cmd)
        if rc != 0:
            if rc == 101 or "panicked" in se:
                failures.append(("panic-forward", se.strip()[-300:], fpath, " ".join(cmd)))
            notes.append(f"write-case {os.path.basename(fpath)} {' '.join(cmd[4:])} rc={rc}: {se.strip()[:160]}")
            continue
        with open(wpath, "rb") as f:
            case0 = tomllib.load(f)
        # the point-free mutation of this draw
        case = copy.deepcopy(case0)
        tags, regions = [], {}
        targets = movable if len(movable) == 1 or rng.random() < 0.45 else [rng.choice(movable)]
        for i in targets:
            v = case["vehicles"][i]
            rm_contact(v)
            v.pop("length", None)
            v.pop("width", None)
            k = rng.choice(["none", "none", "box-in", "box-in", "box-out", "outline", "outline"])
            if k == "box-in":
                lo, hi = box_in(rng, v, truth[i])
                regions[i] = ("box-in", lo, hi)
            elif k == "box-out":
                r = box_out(rng, v, truth[i], fwd["model"] == "planar")
                if r is None:
                    k = "none"
                else:
                    regions[i] = ("box-out", round(r[2], 3), r[0], r[1])
            elif k == "outline":
                kk, lo, hi = outline(rng, v, info["dims"][i], truth[i])
                regions[i] = ("outline", kk, lo, hi)
            tag = f"v{i + 1}:{k}"
            if fwd["model"] != "planar" and rng.random() < 0.3 and yaw_only(v):
                tag += "+yaw-only"
            tags.append(tag)
        info["regions"] = regions
        crosses = {}
        for i, reg in regions.items():
            t = truth[i]
            lo, hi = reg[-2], reg[-1]
            plan = plan_line_crosses_rect(t["r"][:2], t["S"][:2], lo[:2], hi[:2], tol=0.0)
            full = plan if reg[0] == "outline" else line_crosses_box(t["r"], t["S"], lo, hi, tol=0.0)
            crosses[i] = {"yaw": plan, "full": full}
        info["truth_crosses"] = crosses
        info["truth_speeds"] = case0["truth"]["speeds"]
        label = f"{info['shape']} {info['layout']} ev={ev or '-'} " + " ".join(tags)
        cpath = os.path.join(a.work, f"r{runs:03d}.toml")
        with open(cpath, "w") as f:
            f.write(f"# fuzz_lines: {label}; from {os.path.basename(wpath)} (forward {os.path.basename(fpath)}, "
                    f"{' '.join(cmd[4:])})\n# true contact points: "
                    + "; ".join(f"vehicle {i + 1} {truth[i]['r'].tolist()}" for i in movable) + "\n" + dumps(case))
        prof = rng.random() < 0.35
        rcmd = [a.bin, "reconstruct", cpath, "--json"] + ([] if prof else ["--no-profile"])
        if runs % mc_every == mc_every // 2 and mcs < a.mc_runs:
            rcmd += ["--mc", "200", "--seed", "1"]
            mcs += 1
        rc, so, se, dt = run(rcmd)
        runs += 1
        found = []
        out = None
        status = "timeout" if rc == "timeout" else f"exit{rc}"
        if rc == "timeout":
            found.append(("timeout", f"> {TIMEOUT} s"))
        if rc == 101 or "panicked" in se:
            found.append(("panic", se.strip()[-400:]))
        if rc == 2:
            found.append(("exit2-on-valid-case", se.strip()[:300]))
        if rc in (0, 1):
            try:
                out = strict_json(so)
                status = out.get("status")
            except NonFinite as ex:
                found.append(("nan-or-inf-in-json", f"token {ex}"))
                out = json.loads(so)
                status = out.get("status")
            except Exception as ex:  # noqa: BLE001
                found.append(("bad-json", str(ex)[:200]))
        if out is not None:
            if status not in STATUSES:
                found.append(("unknown-status", f"{status!r}"))
            if (rc == 0) != (status == "converged") or out.get("trustworthy") != (status == "converged"):
                found.append(("exit-status-mismatch", f"exit {rc}, status {status}, trustworthy {out.get('trustworthy')}"))
            if fwd["vehicles"] and not out.get("lines_of_action") and status == "converged":
                found.append(("no-line-reported", "converged, lines_of_action empty although a contact was removed"))
            vv, cov = check(out, case, info, truth)
            found += vv
            for k, hits in cov.items():
                c = coverage.setdefault(k, [0, 0, 0])
                for h in hits:
                    if h is None:
                        c[2] += 1
                    else:
                        c[0] += bool(h)
                        c[1] += 1
            for i in regions:
                if not all(crosses[i].values()):
                    lab = case["vehicles"][i]["label"]
                    act = [c for c in out.get("active_constraints") or [] if f"line of action of {lab} " in c]
                    bo = by_shape.setdefault("region excl. truth", {})
                    k = f"{status}{' +active' if act else ''}"
                    bo[k] = bo.get(k, 0) + 1
        statuses[status] = statuses.get(status, 0) + 1
        sh = by_shape.setdefault(info["shape"], {})
        sh[status] = sh.get(status, 0) + 1
        if "dist" in info:
            dists += info.pop("dist")
        print(f"[{runs:3d}] {os.path.basename(cpath)} {label} prof={int(prof)}{' mc' if '--mc' in rcmd else ''} "
              f"-> {status} ({dt:.1f}s)", flush=True)
        for cls, detail in found:
            base = f"{cls}__{os.path.basename(cpath)[:-5]}"
            shutil.copy(cpath, os.path.join(a.keep, base + ".toml"))
            with open(os.path.join(a.keep, base + ".out.json"), "w") as f:
                f.write(so)
            with open(os.path.join(a.keep, base + ".stderr"), "w") as f:
                f.write(" ".join(rcmd) + "\n" + se)
            failures.append((cls, detail, os.path.join(a.keep, base + ".toml"), label))
            print(f"      FAIL {cls}: {detail}", flush=True)

    print("\n==== summary ====")
    print(f"reconstructs: {runs} in {time.time() - t0:.0f} s, forward draws: {idx}, seed {a.seed}, bin {a.bin}")
    print("statuses: " + ", ".join(f"{k} {v}" for k, v in sorted(statuses.items(), key=lambda kv: -kv[1])))
    for k, d in sorted(by_shape.items()):
        print(f"  {k:16s} " + ", ".join(f"{s} {n}" for s, n in sorted(d.items(), key=lambda kv: -kv[1])))
    print("coverage over converged runs (hits/n; 'no ci' counted apart):")
    for k, (h, n, nn) in sorted(coverage.items()):
        if n:
            print(f"  {k:32s} {h}/{n} = {100.0 * h / n:5.1f} %" + (f"   (no ci95: {nn})" if nn else ""))
        else:
            print(f"  {k:32s} 0 with an interval" + (f"   (no ci95: {nn})" if nn else ""))
    if dists:
        ds = np.array(dists)
        print(f"distance of the true contact point from the fitted 3-D line: median {np.median(ds[:, 0]):.4f} m, "
              f"max {ds[:, 0].max():.4f} m over {len(ds)} lines (max foot sigma median {np.median(ds[:, 1]):.4f} m)")
    classes = {}
    for cls, detail, path, label in failures:
        classes.setdefault(cls, []).append((detail, path, label))
    print(f"failures: {len(failures)} in {len(classes)} classes")
    for cls, items in sorted(classes.items()):
        print(f"-- {cls}: {len(items)}")
        for detail, path, label in items:
            print(f"   {path} [{label}]\n      {detail}")
    if notes:
        print(f"notes ({len(notes)}):")
        for n in notes:
            print("  " + n)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
