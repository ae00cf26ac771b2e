#!/usr/bin/env python3
"""Bounded, deterministic fuzz of `precrash reconstruct` for "confident and wrong" answers.

Stdlib only (Python >= 3.11 for tomllib). Not part of the build or CI.

It draws forward cases of varied structure from cases/forward-example.toml
(masses 800-40 000 kg incl. a truck, a quasi-fixed object of 1e7 kg at speed
0, headings, contact points, impact law with restitution 0 / 0.1 / 0.5,
theta and theta_b ranges, central impacts), writes synthetic cases with
`forward --write-case` and several evidence sets, mutates them (one speed
given, restitution given as data / as bounds / bounds excluding the truth,
only one vehicle's EDR, planar data, a missing component, speed bounds tight
around or excluding the truth, huge-sigma placeholders, heading windows and
headings shifted by whole turns) and runs `reconstruct --json`.

Every exit-0 answer is checked:
  (a) energy_dissipated >= -1e-6 * (KE before, at the estimate)
  (b) restitution within [0, 1] or the given bounds / value (tol 1e-6)
  (c) each true (estimated) speed within 4 reported sigma of the estimate
  (d) ci95 holds the true speed (coverage counted by ci_method; a miss by
      more than 4 sigma-equivalents is a violation, others are counted)
  (e) no NaN / inf / null in the estimates, chi2, sigma
  (f) sigma sane vs the speed bounds: sigma > 0, 2*1.96*sigma <= width of
      the bounds, estimate within the bounds
  plus: the truth heading inside the heading ci95 (unknown headings),
  converged although the case's own bounds exclude the truth (misspecified),
  any panic (exit 101 / 'panicked' on stderr), a timeout, and exit 2 for a
  case written by the tool itself (unmutated).

Violations are copied to /tmp/fuzz-findings/ (case + JSON + stderr).

Usage: python3 tests/data/fuzz_estimator.py [--bin /tmp/precrash-snapshot]
       [--max-runs 150] [--profiles 30] [--seed 20261216]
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

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BASE = os.path.join(REPO, "cases", "forward-example.toml")
WORK = "/tmp/fuzz-work"
FIND = "/tmp/fuzz-findings"
TIMEOUT = 60


# ---------------------------------------------------------------- TOML out
def tv(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(tv(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {tv(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def flat(v):
    return not isinstance(v, dict) or all(not isinstance(x, (dict, list)) or
                                          (isinstance(x, list) and not any(isinstance(y, dict) for y in x))
                                          for x in v.values())


def emit(d, prefix, out):
    for k, v in d.items():
        if isinstance(v, dict) and not (prefix and flat(v)):
            continue
        if isinstance(v, list) and v and isinstance(v[0], dict):
            continue
        out.append(f"{k} = {tv(v)}")
    for k, v in d.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict) and not (prefix and flat(v)):
            out.append(f"\n[{name}]")
            emit(v, name, out)
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                out.append(f"\n[[{name}]]")
                emit(item, name, out)


def dumps(d):
    out = []
    emit(d, "", out)
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- runner
def run(args, timeout=TIMEOUT):
    t0 = time.time()
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


# ---------------------------------------------------------------- structures
def vehicle(rng, kind):
    if kind == "car":
        m = rng.uniform(800, 3000)
        L, W = 4.5 * (m / 1500) ** (1 / 3), 1.8
        inertia = [0.3 * m, m * (L * L + 1.5 ** 2) / 12, m * (L * L + W * W) / 12]
    elif kind == "van":
        m = rng.uniform(3000, 12000)
        L, W = 7.0, 2.3
        inertia = [0.5 * m, m * (L * L + 2.5 ** 2) / 12, m * (L * L + W * W) / 12]
    elif kind == "truck":
        m = 40000.0
        L, W = 16.0, 2.55
        inertia = [1.0 * m, m * (L * L + 3.5 ** 2) / 12, m * (L * L + W * W) / 12]
    else:  # quasi-fixed object
        m = 1e7
        L, W = 10.0, 10.0
        inertia = [m * 10, m * 10, m * 10]
    return m, L, W, [round(x, 3) for x in inertia]


def draw_forward(rng, idx):
    with open(BASE, "rb") as f:
        d = tomllib.load(f)
    kinds = rng.choice([("car", "car"), ("car", "car"), ("van", "car"), ("truck", "car"),
                        ("car", "truck"), ("car", "fixed"), ("truck", "fixed")])
    e = rng.choice([0.0, 0.1, 0.5])
    h1 = rng.uniform(-180, 180)
    layout = rng.choice(["head-on", "oblique", "side"])
    if kinds[1] == "fixed":
        h2 = rng.uniform(-180, 180)
    elif layout == "side":
        h2 = h1 + rng.choice([-90, 90]) + rng.uniform(-30, 30)
    else:
        h2 = h1 + 180 + rng.uniform(-70, 70) * (0.1 if layout == "head-on" else 1)
    vs = []
    for i, kind in enumerate(kinds):
        m, L, W, inertia = vehicle(rng, kind)
        v = d["vehicles"][i]
        v["label"] = f"{kind}{i + 1}"
        v["mass"] = round(m, 1)
        v["inertia"] = inertia
        v["heading"] = round(h1 if i == 0 else h2, 3)
        if kind == "fixed":
            v["speed"] = 0.0
            v["contact"] = [round(rng.uniform(-1, 1), 3), round(rng.uniform(-1, 1), 3), 0.0]
        else:
            v["speed"] = round(rng.uniform(5, 30) if kind != "truck" else rng.uniform(5, 22), 3)
            if i == 1 and layout == "side" and kinds[1] != "fixed":
                v["contact"] = [round(rng.uniform(-L / 3, L / 3), 3), round(W / 2, 3), round(rng.uniform(-0.2, 0.3), 3)]
            else:
                v["contact"] = [round(L / 2, 3), round(rng.uniform(-0.7, 0.7) * W / 2, 3), round(rng.uniform(-0.2, 0.3), 3)]
        vs.append(v)
    imp = d["impact"]
    imp["restitution"] = e
    if rng.random() < 0.1:
        imp["theta"] = math.inf
    else:
        imp["theta"] = round(rng.choice([-1, 1]) * rng.uniform(1.5, 12), 3)
    imp["theta_b"] = round(rng.uniform(-0.4, 0.4), 3)
    if kinds[1] == "fixed" or rng.random() < 0.5:
        # normal from vehicle 1 into vehicle 2: roughly along vehicle 1's course
        imp["normal"] = round(h1 + rng.uniform(-25, 25), 3)
    else:
        imp.pop("normal", None)
    d["name"] = f"fuzz-{idx}"
    d["description"] = f"fuzz structure {kinds} {layout} e={e}"
    return d, kinds


# ---------------------------------------------------------------- mutations
def unknown_speeds(c):
    return [i for i, v in enumerate(c["vehicles"]) if isinstance(v.get("speed"), dict)]


def mut_speed_given(c, info, rng):
    cand = unknown_speeds(c)
    if len(cand) < 2:
        return None
    i = rng.choice(cand)
    c["vehicles"][i]["speed"] = info["truth"][i]
    return f"speed{i + 1}-given"


def mut_e_given(c, info, rng):
    info["e"] = min(1.0, max(0.0, info["e"]))  # forward's e = 0 law prints e.g. -7e-12
    c.setdefault("impact", {})["restitution"] = info["e"]
    return "e-given"


def mut_e_bounds(c, info, rng):
    e = info["e"]
    lo, hi = max(0.0, e - 0.05), min(1.0, e + 0.05)
    c.setdefault("impact", {})["restitution"] = {"min": round(lo, 6), "max": round(hi, 6)}
    info["e_bounds"] = (lo, hi)
    return "e-bounds"


def mut_e_bounds_excl(c, info, rng):
    e = info["e"]
    lo, hi = (e + 0.25, min(1.0, e + 0.5)) if e < 0.5 else (0.0, e - 0.25)
    c.setdefault("impact", {})["restitution"] = {"min": round(lo, 6), "max": round(hi, 6)}
    info["e_bounds"] = (lo, hi)
    info["misspecified"] = "restitution bounds exclude the true e"
    return "e-bounds-excluding-truth"


def mut_one_edr(c, info, rng):
    have = [i for i, v in enumerate(c["vehicles"]) if "edr" in v]
    if len(have) < 2:
        return None
    i = rng.choice(have)
    v = c["vehicles"][i]
    del v["edr"]
    if not any(k in v for k in ("after", "runout", "departure", "edr")):
        return None
    return f"edr-only-vehicle{2 - i}"


def planarise(v):
    a = v.get("after")
    if not a:
        return False
    a["velocity"] = a["velocity"][:2]
    if isinstance(a["velocity_sigma"], list):
        a["velocity_sigma"] = a["velocity_sigma"][:2]
    if "angular_velocity" in a:
        a["angular_velocity"] = a["angular_velocity"][2:]
        if isinstance(a["angular_velocity_sigma"], list):
            a["angular_velocity_sigma"] = a["angular_velocity_sigma"][2:]
    return True


def mut_planar(c, info, rng):
    ok = [planarise(v) for v in c["vehicles"]]
    return "planar" if any(ok) else None


def mut_missing(c, info, rng):
    cand = [i for i, v in enumerate(c["vehicles"]) if "after" in v]
    if not cand:
        return None
    i = rng.choice(cand)
    a = c["vehicles"][i]["after"]
    if rng.random() < 0.5 or "angular_velocity" not in a:
        a["velocity"] = a["velocity"][:2]
        return f"vz-missing-vehicle{i + 1}"
    del a["angular_velocity"]
    del a["angular_velocity_sigma"]
    return f"omega-missing-vehicle{i + 1}"


def mut_bounds_tight(c, info, rng):
    cand = unknown_speeds(c)
    if not cand:
        return None
    i = rng.choice(cand)
    t = info["truth"][i]
    w = rng.choice([0.05, 0.2, 1.0])
    c["vehicles"][i]["speed"] = {"min": round(max(0.0, t - w), 6), "max": round(t + w, 6)}
    return f"speed{i + 1}-bounds-tight-{w}"


def mut_bounds_excl(c, info, rng):
    cand = unknown_speeds(c)
    if not cand:
        return None
    i = rng.choice(cand)
    t = info["truth"][i]
    if rng.random() < 0.5:
        c["vehicles"][i]["speed"] = {"min": round(t + 1.0, 6), "max": round(t + 15.0, 6)}
    else:
        c["vehicles"][i]["speed"] = {"min": 0.0, "max": round(max(0.5, t - 1.0), 6)}
    info["misspecified"] = f"speed {i + 1} bounds exclude the truth"
    return f"speed{i + 1}-bounds-excluding-truth"


def mut_huge_sigma(c, info, rng):
    cand = [i for i, v in enumerate(c["vehicles"]) if "after" in v]
    if not cand:
        return None
    i = rng.choice(cand)
    a = c["vehicles"][i]["after"]
    n = len(a["velocity"])
    s = a["velocity_sigma"]
    sig = list(s) if isinstance(s, list) else [s] * n
    j = rng.randrange(n)
    a["velocity"][j] = 0.0
    sig[j] = rng.choice([700.0, 300.0])
    a["velocity_sigma"] = sig
    return f"placeholder-v{i + 1}[{j}]-sigma{sig[j]:g}"


def mut_heading_shift(c, info, rng):
    k = rng.choice([360.0, -360.0, 720.0, -720.0])
    for i, v in enumerate(c["vehicles"]):
        if isinstance(v["heading"], dict):
            h = v["heading"]
            v["heading"] = {"min": h["min"] + k, "max": h["max"] + k}
            if abs(v["heading"]["min"]) > 720 or abs(v["heading"]["max"]) > 720:
                v["heading"] = {"min": h["min"] - math.copysign(360, k), "max": h["max"] - math.copysign(360, k)}
            return f"heading{i + 1}-window-shift"
    i = rng.randrange(2)
    h = c["vehicles"][i]["heading"]
    c["vehicles"][i]["heading"] = h + (k if abs(h + k) <= 720 else -k)
    return f"heading{i + 1}-known-shift"


MUTATIONS = [mut_speed_given, mut_e_given, mut_e_bounds, mut_e_bounds_excl, mut_one_edr,
             mut_planar, mut_missing, mut_bounds_tight, mut_bounds_excl, mut_huge_sigma,
             mut_heading_shift]


# ---------------------------------------------------------------- checks
def finite(x):
    return isinstance(x, (int, float)) and math.isfinite(x)


def wrap(a):
    return (a + 180.0) % 360.0 - 180.0


def check(out, case, info):
    """Violations of an exit-0 answer: list of (class, detail)."""
    v = []
    masses = [float(x["mass"]) if not isinstance(x["mass"], dict) else float(x["mass"]["value"])
              for x in case["vehicles"]]
    speeds = []
    for i, veh in enumerate(out["vehicles"]):
        s = veh["speed"]
        if not finite(s.get("value")):
            v.append(("e-nonfinite", f"speed {i + 1} value {s.get('value')}"))
            speeds.append(0.0)
            continue
        speeds.append(s["value"])
    ke = 0.5 * sum(m * x * x for m, x in zip(masses, speeds))
    ed = out.get("energy_dissipated")
    if ed is not None:
        if not finite(ed):
            v.append(("e-nonfinite", f"energy_dissipated {ed}"))
        elif ed < -1e-6 * max(ke, 1.0):
            v.append(("a-energy-gained", f"energy_dissipated {ed:.6g} J, KE before {ke:.6g} J"))
    e = out.get("restitution")
    if e is not None:
        lo, hi = info.get("e_bounds", (0.0, 1.0))
        given = info.get("e_given")
        if not finite(e):
            v.append(("e-nonfinite", f"restitution {e}"))
        elif e < lo - 1e-6 or e > hi + 1e-6:
            v.append(("b-restitution-out-of-bounds", f"e = {e:.6g} outside [{lo:.6g}, {hi:.6g}]"))
        elif given is not None and abs(e - given) > 1e-6:
            v.append(("b-restitution-not-given-value", f"e = {e:.8g} but given {given:.8g}"))
    for key in ("chi2",):
        if not finite(out.get(key)):
            v.append(("e-nonfinite", f"{key} {out.get(key)}"))
    cov = []
    for i, veh in enumerate(out["vehicles"]):
        s = veh["speed"]
        if not s.get("estimated"):
            continue
        t = info["truth"][i]
        est, sig, ci, meth = s.get("value"), s.get("sigma"), s.get("ci95"), s.get("ci_method")
        if not finite(est):
            continue
        b = case["vehicles"][i]["speed"]
        lo, hi = (b["min"], b["max"]) if isinstance(b, dict) else (est, est)
        if est < lo - 1e-6 * (1 + hi - lo) or est > hi + 1e-6 * (1 + hi - lo):
            v.append(("f-estimate-outside-bounds", f"speed {i + 1} {est:.6g} outside [{lo}, {hi}]"))
        if sig is not None:
            if not finite(sig) or sig <= 0:
                v.append(("e-nonfinite", f"speed {i + 1} sigma {sig}"))
            else:
                z = (est - t) / sig
                if abs(z) > 4:
                    v.append(("c-truth-beyond-4-sigma",
                              f"speed {i + 1}: {est:.4f} ± {sig:.4g} m/s, truth {t:.4f} ({z:+.1f} σ), ci95 {ci} ({meth}); e {out.get('restitution')}, active {out.get('active_constraints')}, chi2 {out.get('chi2'):.3f}/{out.get('dof')}"))
                if 2 * 1.96 * sig > (hi - lo) * (1 + 1e-9):
                    v.append(("f-sigma-wider-than-bounds",
                              f"speed {i + 1}: σ {sig:.4g} vs bounds [{lo}, {hi}]"))
        if ci is None:
            v.append(("h-converged-estimated-speed-without-interval",
                      f"speed {i + 1}: {est:.4f} m/s, sigma {sig}, at_bound {s.get('at_bound')}, truth {t:.4f}, bounds [{lo}, {hi}]"))
            continue
        if not all(finite(x) for x in ci):
            v.append(("e-nonfinite", f"speed {i + 1} ci95 {ci}"))
            continue
        hit = ci[0] - 1e-9 <= t <= ci[1] + 1e-9
        cov.append((meth, hit))
        if not hit:
            half = max((ci[1] - ci[0]) / 2, 1e-12)
            miss = min(abs(t - ci[0]), abs(t - ci[1])) / (half / 1.96)
            if miss > 2.04:  # truth beyond ~4 sigma-equivalents from the estimate
                v.append(("d-ci95-far-miss",
                          f"speed {i + 1}: ci95 [{ci[0]:.4f}, {ci[1]:.4f}] ({meth}), estimate {est:.4f}, truth {t:.4f}"))
        if ci[0] < lo - 1e-6 or ci[1] > hi + 1e-6:
            v.append(("f-ci95-outside-bounds",
                      f"speed {i + 1}: ci95 [{ci[0]:.4f}, {ci[1]:.4f}] ({meth}) vs bounds [{lo}, {hi}]"))
    for i, veh in enumerate(out["vehicles"]):
        h = veh.get("heading_deg") or {}
        if not h.get("estimated") or h.get("ci95") is None:
            continue
        th = info["headings"][i]
        lo, hi = h["ci95"]
        c0 = h["value"]
        d = wrap(th - c0)
        if not (wrap(lo - c0) - 1e-6 <= d <= wrap(hi - c0) + 1e-6):
            sig = h.get("sigma")
            if sig and abs(d) / sig > 4:
                v.append(("c-heading-truth-beyond-4-sigma",
                          f"heading {i + 1}: {c0:.3f} ± {sig:.3g}°, truth {th:.3f}, ci95 {h['ci95']}; e {out.get('restitution')}, active {out.get('active_constraints')}, chi2 {out.get('chi2'):.3f}/{out.get('dof')}"))
        cov.append(("heading-" + str(h.get("ci_method")), abs(d) <= max(abs(wrap(lo - c0)), abs(wrap(hi - c0))) + 1e-6
                    and wrap(lo - c0) - 1e-6 <= d <= wrap(hi - c0) + 1e-6))
    for w in out.get("warnings", []):
        if "not the data, decides" in w and "sits on its bound" in w:
            v.append(("h-exit0-although-bound-decides", w))
    if info.get("misspecified"):
        v.append(("g-converged-on-misspecified-case",
                  f"{info['misspecified']}; speeds {['%.4f ± %s' % (x['speed']['value'], x['speed']['sigma']) for x in out['vehicles']]}, "
                  f"truth {info['truth']}, chi2 {out.get('chi2'):.4g}/{out.get('dof')} p={out.get('p_value')}"))
    return v, cov


# ---------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="/tmp/precrash-snapshot")
    ap.add_argument("--max-runs", type=int, default=150)
    ap.add_argument("--profiles", type=int, default=30)
    ap.add_argument("--probes", type=int, default=10, help="refits with the true e of a 4-sigma miss (counted in --max-runs)")
    ap.add_argument("--seed", type=int, default=20261216)
    ap.add_argument("--budget-s", type=float, default=1380.0, help="stop starting runs after this wall time")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    for d in (WORK, FIND):
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
    t_start = time.time()
    statuses, coverage, violations, notes = {}, {}, [], []
    runs = 0
    probes = 0
    # which runs get profiles: spread deterministically
    prof_every = max(1, a.max_runs // max(1, a.profiles))
    idx = 0
    while runs < a.max_runs and time.time() - t_start < a.budget_s:
        idx += 1
        fwd, kinds = draw_forward(rng, idx)
        fpath = os.path.join(WORK, f"f{idx:03d}.toml")
        with open(fpath, "w") as f:
            f.write(dumps(fwd))
        rc, so, se, _ = run([a.bin, "forward", fpath, "--json"])
        if rc != 0:
            notes.append(f"forward {fpath} rc={rc}: {se.strip()[:160]}")
            continue
        fj = json.loads(so)
        if fj.get("energy_dissipated") is None or fj["energy_dissipated"] < 0 or fj.get("restitution") is None:
            notes.append(f"forward {fpath}: rejected draw (energy {fj.get('energy_dissipated')}, e {fj.get('restitution')})")
            if fj.get("energy_dissipated") is not None and fj["energy_dissipated"] < 0:
                ke = sum(x["kinetic_energy_before"] for x in fj["vehicles"])
                fe = os.path.join(FIND, f"forward-energy-gained__f{idx:03d}.toml")
                shutil.copy(fpath, fe)
                warned = "energy" in se.lower() or "gain" in se.lower()
                violations.append(("forward-energy-gained",
                                   f"forward exit {rc}, impact law gains {-fj['energy_dissipated']:.4g} J of {ke:.4g} J before "
                                   f"(e {fj['restitution']:.3g}); warned on stderr: {warned}", fe, "forward"))
            continue
        e_true = fj["restitution"]
        ev = rng.choice(["", "", "edr", "edr,ees", "runout,rotation,departure", "runout,rotation,departure,edr"])
        ev_only = bool(ev) and rng.random() < 0.5
        free_h = rng.choice([0, 0, 1, 2]) if kinds[1] != "fixed" else rng.choice([0, 1])
        seed = rng.randrange(1 << 30)
        wpath = os.path.join(WORK, f"w{idx:03d}.toml")
        cmd = [a.bin, "forward", fpath, "--write-case", wpath, "--noise", "0.05", "--seed", str(seed), "--force"]
        if free_h:
            cmd += ["--free-heading", str(free_h), "--heading-window", str(rng.choice([30, 90, 170]))]
        if rng.random() < 0.3:
            cmd += ["--impulse-sigma", str(round(0.02 * fj["impulse"]["magnitude"], 3))]
        if rng.random() < 0.3:
            cmd += ["--speed-bounds", rng.choice(["0,60", "1,40", "0,200"])]
        if ev:
            cmd += ["--evidence", ev] + (["--evidence-only"] if ev_only else [])
        rc, so, se, _ = run(cmd)
        if rc != 0:
            notes.append(f"write-case {' '.join(cmd[2:])} rc={rc}: {se.strip()[:200]}")
            if rc == 101 or "panicked" in se:
                violations.append(("panic", "forward --write-case panicked", fpath, se[-300:]))
            continue
        with open(wpath, "rb") as f:
            case0 = tomllib.load(f)
        truth = case0["truth"]["speeds"]
        headings = case0["truth"]["headings"]
        # jobs: the tool's own case, then mutations (fixed object: its speed 0 given)
        jobs = [("as-written", None)]
        for m in rng.sample(MUTATIONS, 3):
            jobs.append((m.__name__, m))
        for name, m in jobs:
            if runs >= a.max_runs:
                break
            case = copy.deepcopy(case0)
            info = {"truth": truth, "headings": headings, "e": e_true}
            tags = []
            if kinds[1] == "fixed" and name != "as-written":
                case["vehicles"][1]["speed"] = 0.0
                tags.append("object-speed-0-given")
            if m is not None:
                tag = m(case, info, rng)
                if tag is None:
                    continue
                tags.append(tag)
                if m is mut_e_given:
                    info["e_given"] = e_true
                    info["e_bounds"] = (e_true, e_true)
            label = "+".join(tags) or "as-written"
            cpath = os.path.join(WORK, f"r{runs:03d}-w{idx:03d}.toml")
            if m is None and not tags:
                shutil.copy(wpath, cpath)
            else:
                with open(cpath, "w") as f:
                    f.write(f"# fuzz: {label}; source {wpath}\n" + dumps(case))
            prof = runs % prof_every == 0 and runs // prof_every < a.profiles
            rcmd = [a.bin, "reconstruct", cpath, "--json"] + ([] if prof else ["--no-profile"])
            rc, so, se, dt = run(rcmd)
            runs += 1
            status = "timeout" if rc == "timeout" else f"exit{rc}"
            out = None
            if rc in (0, 1):
                try:
                    out = json.loads(so)
                    status = out["status"]
                except Exception as ex:  # noqa: BLE001
                    status = f"bad-json(exit{rc})"
                    violations.append(("bad-json", str(ex)[:100], cpath, se[-200:]))
            statuses[status] = statuses.get(status, 0) + 1
            row = f"[{runs:3d}] {os.path.basename(cpath)} {kinds} ev={ev or '-'}{' only' if ev_only else ''} fh={free_h} {label} prof={int(prof)} -> {status} ({dt:.1f}s)"
            print(row, flush=True)
            found = []
            if rc == "timeout":
                found.append(("timeout", f"> {TIMEOUT} s"))
            if rc == 101 or "panicked" in se:
                found.append(("panic", se.strip()[-300:]))
            if rc == 2:
                if label == "as-written":
                    found.append(("exit2-on-tool-written-case", se.strip()[:300]))
                else:
                    notes.append(f"exit 2 on mutated {cpath} ({label}): {se.strip()[:200]}")
            if rc == 0 and out is not None:
                if out.get("status") != "converged" or out.get("trustworthy") is not True:
                    found.append(("exit0-not-converged", f"status {out.get('status')} trustworthy {out.get('trustworthy')}"))
                vv, cov = check(out, case, info)
                found += vv
                for meth, hit in cov:
                    if info.get("misspecified"):
                        meth = "misspecified-" + meth  # bounds exclude the truth: counted apart
                    c = coverage.setdefault(meth, [0, 0])
                    c[0] += hit
                    c[1] += 1
            if probes < a.probes and any(c.startswith("c-") for c, _ in found) and not info.get("misspecified"):
                probes += 1
                pc = copy.deepcopy(case)
                pc.setdefault("impact", {})["restitution"] = min(1.0, max(0.0, e_true))
                ppath = cpath[:-5] + "-probe-true-e.toml"
                with open(ppath, "w") as f:
                    f.write(f"# probe of {cpath}: restitution fixed at the true e\n" + dumps(pc))
                prc, pso, pse, _ = run([a.bin, "reconstruct", ppath, "--json", "--no-profile"])
                runs += 1
                try:
                    pj = json.loads(pso)
                    msg = (f"probe with true e = {e_true:.3g} given: {pj['status']}, chi2 {pj['chi2']:.3f} "
                           f"(reported {out['chi2']:.3f}, delta {pj['chi2'] - out['chi2']:+.3f}), speeds "
                           f"{[round(x['speed']['value'], 4) for x in pj['vehicles']]}, headings "
                           f"{[round(x['heading_deg']['value'], 3) for x in pj['vehicles']]}")
                except Exception:  # noqa: BLE001
                    msg = f"probe exit {prc}: {pse.strip()[:150]}"
                found = [(c, d + ("\n      " + msg if c.startswith("c-") else "")) for c, d in found]
                shutil.copy(ppath, os.path.join(FIND, os.path.basename(ppath)))
            for cls, detail in found:
                base = f"{cls}__{os.path.basename(cpath)[:-5]}"
                shutil.copy(cpath, os.path.join(FIND, base + ".toml"))
                with open(os.path.join(FIND, base + ".out.json"), "w") as f:
                    f.write(so)
                with open(os.path.join(FIND, base + ".stderr"), "w") as f:
                    f.write(" ".join(rcmd) + "\n" + se)
                violations.append((cls, detail, os.path.join(FIND, base + ".toml"), label))
                print(f"      VIOLATION {cls}: {detail}", flush=True)

    print("\n==== summary ====")
    print(f"reconstructs: {runs} in {time.time() - t_start:.0f} s, forward draws: {idx}")
    print("statuses:", ", ".join(f"{k} {v}" for k, v in sorted(statuses.items(), key=lambda kv: -kv[1])))
    print("ci95 coverage over exit-0 estimates, by method (unknown speeds; heading-* unknown headings):")
    for meth, (h, n) in sorted(coverage.items()):
        print(f"  {meth:20s} {h}/{n} = {100.0 * h / n:.1f} %")
    classes = {}
    for cls, detail, path, label in violations:
        classes.setdefault(cls, []).append((detail, path, label))
    print(f"violations: {len(violations)} in {len(classes)} classes")
    for cls, items in sorted(classes.items()):
        print(f"-- {cls}: {len(items)}")
        for detail, path, label in items:
            print(f"   {path} [{label}]\n      {detail}")
    if notes:
        print(f"notes ({len(notes)}):")
        for n in notes:
            print("  " + n)
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
