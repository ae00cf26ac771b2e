#!/usr/bin/env python3
"""scipy baseline for precrash's speed benchmarks (issue 9).

Not used by CI and not needed to build or test precrash. Requirements
(Python >= 3.11 for tomllib):

    python3 -m pip install numpy scipy

Run from the repository root:

    python3 benches/baseline_scipy.py                      # every cases/*.toml
    python3 benches/baseline_scipy.py cases/seed-table1.toml --runs 20

What it does, written from docs/conventions.md, docs/inverse.md,
docs/case-format.md and docs/evidence.md (not ported from the Rust code):
the *translational* formulation of each case, solved by
scipy.optimize.least_squares with bounds from 5 deterministic starts.

Unknowns
  * each speed given as { min, max }: bounded by the case's bounds, m/s;
  * each heading given as { min, max }: bounded by its window (radians inside);
  * the impulse on vehicle 2 as Cartesian components S = (S_n, S_t, S_b) in the
    collision frame: S_n >= 0 (lower bound 0), S_t and S_b free. S_b is held at
    0 (and said so) when no translational measurement sees it (no measured
    vertical velocity and no |S|);
  * each run-out deceleration a = g (f cos(atan G) + sin(atan G)) whose drag
    factor f is uncertain: a parameter (> 0) with a Gaussian prior, its sigma
    propagated to first order from the drag (or friction and braked share).
Predictions (rigid3d, translational part)
  v'_i = v_i + s_i S_G / m_i, s_1 = -1, s_2 = +1, v_i = speed_i R(h_i) e_x,
  taken in the body frame (R(h_i)^T v'_i) or the ground frame as the case says.
Residuals (predicted - measured) / sigma for
  * measured post-impact CG velocity components ([vehicles.after] velocity);
  * |S| ([impact] impulse = { value, sigma } or [priors] impulse);
  * EDR delta-v, R(h_i)^T (v'_i - v_i), 2 components, pre-impact body frame;
  * departure course atan2(v'_y, v'_x), ground frame, wrapped into (-180, 180];
  * run-out distance d = |v'_i,horizontal|^2 / (2 a_i);
  * the Gaussian priors: run-out decelerations, speeds and headings given as
    { value, sigma }.
Left out, and printed per case: angular velocities, run-out rotation, crush
(EES / deformation energy: the energy balance needs the rotational energy),
the restitution constraint at O (needs the rotation at O), the no-energy-gain
constraint and the friction cone (not bounds: least_squares only takes boxes).
Cases with a model other than rigid3d, or inputs this baseline does not read
(uniform or Gaussian masses, an exact |S|, theta priors, ...), or without any
unknown (forward cases), are skipped with the reason.

Starts (5, deterministic): every bounded unknown (speeds, headings) at the
same fraction q of its box, q = 1/2, 1/4, 3/4, 1/8, 7/8 (the midpoint, the
quartiles, the octiles 1/8 and 7/8); a speed box with an infinite end is
replaced by [lo, lo + 60 m/s] for choosing the start. Decelerations and prior-
held parameters start at their prior values. The impulse starts along n:
S = (S0, 0, 0), S0 the measured |S| where there is one, else the reduced mass
times the closing speed |v_2 - v_1| at the start's speeds and headings (at
least the reduced mass times 1 m/s). The best of the 5 local solutions (least
chi^2) is kept. least_squares runs with method "trf", x_scale "jac", a
2-point finite-difference Jacobian and its default tolerances (1e-8), as a
user of scipy would call it.

Timing: time.perf_counter around the whole 5-start solve, one warm-up solve,
then the median of --runs (default 20, at least 20) solves, in-process. Each
case prints the solution, chi^2, the median and a machine-readable line

    baseline_ms <case-file-stem> <median_ms>

For cases/seed-table1.toml the result is compared with the known answer
(docs/inverse.md, "Table 1").
"""

from __future__ import annotations

import argparse
import math
import pathlib
import statistics
import sys
import time
import tomllib

import numpy as np
from scipy.optimize import least_squares

G = 9.80665  # m/s^2, docs/evidence.md
FRACTIONS = (0.5, 0.25, 0.75, 0.125, 0.875)  # the 5 starts
SIGNS = (-1.0, 1.0)  # s_1, s_2: vehicle 1 receives -S, vehicle 2 +S

# Known answer on Table 1 (docs/inverse.md, "Table 1"): quantity, value, tolerance.
TABLE1 = [
    ("truck speed (m/s)", 19.418, 0.002),
    ("car speed (m/s)", 25.012, 0.002),
    ("truck heading (deg)", -16.87, 0.01),
    ("|S| (N s)", 35300.0, 50.0),
    ("chi2", 0.15, 0.01),
]


class Unsupported(Exception):
    """An input the baseline does not read: the case is skipped with this reason."""


def wrap_deg(a: float) -> float:
    """Into (-180, 180]."""
    a = math.fmod(a, 360.0)
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def is_num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def exact(value, key: str) -> float:
    """A number known exactly; the baseline does not propagate uncertain inputs."""
    if is_num(value):
        return float(value)
    raise Unsupported(f"`{key}` is not a plain number ({value!r}): uncertain inputs are not read")


def gauss(value, key: str):
    """(value, sigma): sigma 0 for a bare number."""
    if is_num(value):
        return float(value), 0.0
    if isinstance(value, dict) and set(value) == {"value", "sigma"}:
        return float(value["value"]), float(value["sigma"])
    raise Unsupported(f"`{key}` is neither a number nor {{ value, sigma }}: {value!r}")


class Problem:
    """The translational least-squares problem of one case."""

    def __init__(self, case: dict):
        model = case.get("model")
        if model != "rigid3d":
            raise Unsupported(f"model {model!r}: the baseline is the rigid3d translational formulation")
        vehicles = case.get("vehicles", [])
        if len(vehicles) != 2:
            raise Unsupported("needs exactly two [[vehicles]]")
        for i, v in enumerate(vehicles):
            if v.get("kind") == "fixed":
                raise Unsupported(f"vehicles[{i}] is a fixed object (no mass): not in the baseline")
            if "mass" not in v:
                raise Unsupported(f"vehicles[{i}] has no mass")
        impact = case.get("impact", {})
        priors = case.get("priors", {})
        for key in ("theta", "theta_b", "restitution"):
            if key in priors:
                raise Unsupported(f"[priors] {key} is not read by the baseline")

        self.names, self.units, self.lo, self.hi = [], [], [], []
        self.start_rule = []  # per parameter: ("box", lo, hi) or ("value", v) or ("S", k)
        self.priors = []  # (index, value, sigma, label)
        self.notes = []
        self.labels = [v.get("label", f"vehicle {i + 1}") for i, v in enumerate(vehicles)]
        self.masses = [exact(v["mass"], f"vehicles[{i}].mass") for i, v in enumerate(vehicles)]

        # speeds and headings: ("fixed", value) or ("param", index); headings in radians
        self.speed, self.heading = [], []
        for i, v in enumerate(vehicles):
            self.speed.append(self._unknown(v["speed"], f"vehicles[{i}].speed", f"speed {self.labels[i]}", "m/s", 1.0))
            self.heading.append(
                self._unknown(v["heading"], f"vehicles[{i}].heading", f"heading {self.labels[i]}", "deg", math.pi / 180)
            )

        if "normal" in impact:
            self.normal = ("fixed", math.radians(exact(impact["normal"], "impact.normal")))
        else:
            self.normal = ("h2+180", None)  # n along vehicle 2's axis into its front

        # measurements: list of (kind, vehicle, extra, value, sigma, label)
        self.meas = []
        sees_vertical = False
        for i, v in enumerate(vehicles):
            lab = self.labels[i]
            after = v.get("after")
            if after is not None:
                frame = after["frame"]
                vel = [float(x) for x in after["velocity"]]
                sig = after["velocity_sigma"]
                sig = [float(sig)] * len(vel) if is_num(sig) else [float(s) for s in sig]
                for k, (y, s) in enumerate(zip(vel, sig)):
                    self.meas.append(("vel", i, (frame, k), y, s, f"{lab} v'_{'xyz'[k]} ({frame})"))
                sees_vertical |= len(vel) == 3
                if "angular_velocity" in after:
                    self.notes.append(f"{lab}: angular velocities skipped (not part of the translational formulation)")
            edr = v.get("edr")
            if edr is not None:
                dv = [float(x) for x in edr["delta_v"]]
                sig = edr["delta_v_sigma"]
                sig = [float(sig)] * 2 if is_num(sig) else [float(s) for s in sig]
                for k in range(2):
                    self.meas.append(("edr", i, k, dv[k], sig[k], f"{lab} EDR dv_{'xy'[k]}"))
            dep = v.get("departure")
            if dep is not None:
                self.meas.append(("dep", i, None, float(dep["value"]), float(dep["sigma"]), f"{lab} departure (deg)"))
            ro = v.get("runout")
            if ro is not None:
                a0, sa = self._deceleration(ro, i)
                if sa > 0.0:
                    idx = self._param(f"run-out deceleration {lab}", "m/s^2", 1e-6, math.inf, ("value", a0))
                    self.priors.append((idx, a0, sa, f"prior on {lab} run-out deceleration"))
                    decel = ("param", idx)
                else:
                    decel = ("fixed", a0)
                if "distance" in ro:
                    d = ro["distance"]
                    self.meas.append(("dist", i, decel, float(d["value"]), float(d["sigma"]), f"{lab} run-out distance"))
                if "rotation" in ro:
                    self.notes.append(f"{lab}: run-out rotation skipped (needs the yaw rate: not translational)")
            for key in ("ees", "deformation_energy"):
                if key in v:
                    self.notes.append(
                        f"{lab}: crush `{key}` skipped (the energy balance needs the rotational energy after the impact)"
                    )

        for key, src in (("impulse", impact), ("impulse", priors)):
            if key in src:
                val = src[key]
                if is_num(val):
                    raise Unsupported("an exactly known |S| is an equality constraint, not a bound")
                self.meas.append(("absS", None, None, float(val["value"]), float(val["sigma"]), "|S|"))
                sees_vertical = True

        # The impulse, Cartesian in the collision frame.
        self.s_n = self._param("S_n", "N s", 0.0, math.inf, ("S", 0))
        self.s_t = self._param("S_t", "N s", -math.inf, math.inf, ("S", 1))
        if sees_vertical:
            self.s_b = ("param", self._param("S_b", "N s", -math.inf, math.inf, ("S", 2)))
        else:
            self.s_b = ("fixed", 0.0)
            self.notes.append("S_b held at 0: no translational measurement sees it (no vertical velocity, no |S|)")

        # Constraints precrash applies that least_squares (boxes only) cannot.
        contacts = all("contact" in v for v in vehicles)
        if contacts or "restitution" in impact:
            self.notes.append("restitution at O (0 <= e <= 1 or the case's) not applied: needs the rotation at O")
        if "friction" in impact:
            self.notes.append("[impact] friction cone not applied: not a bound")
        self.notes.append("no-energy-gain constraint not applied: not a bound")

        if not self._has_kinematic_unknown():
            raise Unsupported("no unknown speed or heading (a forward case)")
        n_res = len(self.meas) + len(self.priors)
        if n_res == 0:
            raise Unsupported("no measurement")
        self.dof = n_res - len(self.names)

        self.lo = np.array(self.lo)
        self.hi = np.array(self.hi)
        abs_s = [m for m in self.meas if m[0] == "absS"]
        self.s_measured = abs_s[0][3] if abs_s else None
        mu = self.masses[0] * self.masses[1] / (self.masses[0] + self.masses[1])
        self.reduced_mass = mu

    # -- set-up helpers --------------------------------------------------------
    def _param(self, name, unit, lo, hi, start):
        self.names.append(name)
        self.units.append(unit)
        self.lo.append(lo)
        self.hi.append(hi)
        self.start_rule.append(start)
        return len(self.names) - 1

    def _has_kinematic_unknown(self):
        return any(s[0] == "param" for s in self.speed + self.heading)

    def _unknown(self, spec, key, name, unit, scale):
        if is_num(spec):
            return ("fixed", float(spec) * scale)
        if isinstance(spec, dict) and set(spec) == {"min", "max"}:
            lo, hi = float(spec["min"]) * scale, float(spec["max"]) * scale
            if lo == hi:
                return ("fixed", lo)
            box_hi = hi if math.isfinite(hi) else lo + 60.0 * scale
            return ("param", self._param(name, unit, lo, hi, ("box", lo, box_hi)))
        if isinstance(spec, dict) and set(spec) == {"value", "sigma"}:
            val, sig = float(spec["value"]) * scale, float(spec["sigma"]) * scale
            idx = self._param(name, unit, -math.inf, math.inf, ("value", val))
            self.priors.append((idx, val, sig, f"prior on {name}"))
            return ("param", idx)
        raise Unsupported(f"`{key}` form {spec!r} is not read by the baseline")

    def _deceleration(self, ro, i):
        """a = g (f cos alpha + sin alpha) and its first-order sigma (docs/evidence.md)."""
        key = f"vehicles[{i}].runout"
        if "drag" in ro:
            f, sf = gauss(ro["drag"], key + ".drag")
        else:
            mu, smu = gauss(ro["friction"], key + ".friction")
            nb, snb = gauss(ro["braked"], key + ".braked")
            f, sf = mu * nb, math.hypot(nb * smu, mu * snb)
        alpha = math.atan(exact(ro.get("grade", 0.0), key + ".grade"))
        return G * (f * math.cos(alpha) + math.sin(alpha)), G * math.cos(alpha) * sf

    # -- the model -------------------------------------------------------------
    @staticmethod
    def _get(x, ref):
        return ref[1] if ref[0] == "fixed" else x[ref[1]]

    def state(self, x):
        """Pre-impact speeds, headings (rad), S_G, post-impact ground velocities."""
        sp = [self._get(x, r) for r in self.speed]
        hd = [self._get(x, r) for r in self.heading]
        nu = self.normal[1] if self.normal[0] == "fixed" else hd[1] + math.pi
        sn, st, sb = x[self.s_n], x[self.s_t], self._get(x, self.s_b)
        cn, snu = math.cos(nu), math.sin(nu)
        sg = (sn * cn - st * snu, sn * snu + st * cn, sb)
        post = []
        for i in range(2):
            k = SIGNS[i] / self.masses[i]
            post.append((sp[i] * math.cos(hd[i]) + k * sg[0], sp[i] * math.sin(hd[i]) + k * sg[1], k * sg[2]))
        return sp, hd, sg, post

    def residuals(self, x):
        sp, hd, sg, post = self.state(x)
        out = []
        for kind, i, extra, y, s, _ in self.meas:
            if kind == "vel":
                frame, k = extra
                vx, vy, vz = post[i]
                if frame == "body":
                    c, sn = math.cos(hd[i]), math.sin(hd[i])
                    p = (c * vx + sn * vy, -sn * vx + c * vy, vz)[k]
                else:
                    p = post[i][k]
            elif kind == "edr":
                kk = SIGNS[i] / self.masses[i]
                c, sn = math.cos(hd[i]), math.sin(hd[i])
                dx, dy = kk * sg[0], kk * sg[1]
                p = (c * dx + sn * dy, -sn * dx + c * dy)[extra]
            elif kind == "dep":
                vx, vy, _ = post[i]
                out.append(wrap_deg(math.degrees(math.atan2(vy, vx)) - y) / s)
                continue
            elif kind == "dist":
                vx, vy, _ = post[i]
                p = (vx * vx + vy * vy) / (2.0 * self._get(x, extra))
            else:  # absS
                p = math.sqrt(sg[0] ** 2 + sg[1] ** 2 + sg[2] ** 2)
            out.append((p - y) / s)
        for idx, val, sig, _ in self.priors:
            out.append((x[idx] - val) / sig)
        return np.array(out)

    def residual_labels(self):
        return [m[5] for m in self.meas] + [p[3] for p in self.priors]

    def unidentified(self, best, threshold=1e-6):
        """The flat direction of chi2 at the solution, named, or None.

        The Jacobian (least_squares' own, 2-point differences) with unit
        columns: a smallest singular value below `threshold` of the largest
        marks a direction no measurement fixes (docs/inverse.md,
        "Identifiability"); its right singular vector is unscaled to parameter
        units and scaled so that its largest speed entry is 1 m/s."""
        jac = np.asarray(best.jac)
        norms = np.linalg.norm(jac, axis=0)
        norms[norms == 0.0] = 1.0
        _, sv, vt = np.linalg.svd(jac / norms)
        if len(sv) < len(self.names) or sv[-1] < threshold * sv[0]:
            v = vt[-1] / norms
            speeds = [abs(v[r[1]]) for r in self.speed if r[0] == "param"]
            v = v / (max(speeds) if speeds and max(speeds) > 0 else np.max(np.abs(v)))
            return _fmt_direction(self, v, vt[-1])
        return None

    # -- the solve -------------------------------------------------------------
    def starts(self):
        xs = []
        for q in FRACTIONS:
            x = np.zeros(len(self.names))
            for j, rule in enumerate(self.start_rule):
                if rule[0] == "box":
                    x[j] = rule[1] + q * (rule[2] - rule[1])
                elif rule[0] == "value":
                    x[j] = rule[1]
            # the impulse along n, magnitude measured or reduced mass x closing speed
            if self.s_measured is not None:
                s0 = self.s_measured
            else:
                x[self.s_n] = x[self.s_t] = 0.0
                if self.s_b[0] == "param":
                    x[self.s_b[1]] = 0.0
                sp, hd, _, _ = self.state(x)
                dvx = sp[1] * math.cos(hd[1]) - sp[0] * math.cos(hd[0])
                dvy = sp[1] * math.sin(hd[1]) - sp[0] * math.sin(hd[0])
                s0 = self.reduced_mass * max(math.hypot(dvx, dvy), 1.0)
            x[self.s_n] = s0
            x[self.s_t] = 0.0
            if self.s_b[0] == "param":
                x[self.s_b[1]] = 0.0
            xs.append(x)
        return xs

    def solve(self):
        best = None
        for x0 in self.starts():
            r = least_squares(self.residuals, x0, bounds=(self.lo, self.hi), method="trf", x_scale="jac")
            if best is None or r.cost < best.cost:
                best = r
        return best


def _fmt_direction(prob, v, unit_v):
    """v in parameter units; unit_v the same direction in unit-column scaling, which
    decides which entries matter."""
    parts = []
    for j, c in enumerate(v):
        if abs(unit_v[j]) > 1e-3 * np.max(np.abs(unit_v)):
            val, unit = c, prob.units[j]
            if unit == "deg":
                val = math.degrees(c)
            parts.append(f"{val:+.4g} {unit} of {prob.names[j]}")
    return ", ".join(parts) + " together"


def report(path: pathlib.Path, prob: Problem, best, ms: list[float]):
    x = best.x
    sp, hd, sg, _ = prob.state(x)
    chi2 = 2.0 * best.cost
    sn, st, sb = x[prob.s_n], x[prob.s_t], Problem._get(x, prob.s_b)
    print(f"  unknowns {len(prob.names)} ({', '.join(prob.names)}), residuals {len(best.fun)}, dof {prob.dof}")
    for i in range(2):
        tag = "fitted" if prob.speed[i][0] == "param" else "known"
        print(f"  speed   {prob.labels[i]:8s} {sp[i]:10.4f} m/s ({sp[i] * 3.6:7.2f} km/h)  [{tag}]")
    for i in range(2):
        tag = "fitted" if prob.heading[i][0] == "param" else "known"
        print(f"  heading {prob.labels[i]:8s} {wrap_deg(math.degrees(hd[i])):10.3f} deg  [{tag}]")
    print(f"  S (n, t, b) = ({sn:.1f}, {st:.1f}, {sb:.1f}) N s, |S| = {math.sqrt(sn * sn + st * st + sb * sb):.1f} N s")
    for j, name in enumerate(prob.names):
        if name.startswith("run-out"):
            print(f"  {name} = {x[j]:.4f} m/s^2")
    print(f"  chi2 = {chi2:.6g} on {prob.dof} dof; solver status {best.status}, {best.nfev} evaluations (best start)")
    direction = prob.unidentified(best)
    if direction:
        print(f"  NOT IDENTIFIABLE in the translational formulation: chi2 is flat moving {direction};")
        print("    the solution above is where least_squares stopped, not a determined answer")
    worst = int(np.argmax(np.abs(best.fun)))
    print(f"  worst residual: {prob.residual_labels()[worst]} {best.fun[worst]:+.3f} sigma")
    for note in prob.notes:
        print(f"  note: {note}")
    med = statistics.median(ms)
    print(f"  time of the 5-start solve: median {med:.3f} ms over {len(ms)} runs (min {min(ms):.3f}, max {max(ms):.3f})")
    return sp, hd, sg, chi2, med


def compare_table1(sp, hd, sg, chi2):
    got = [sp[0], sp[1], wrap_deg(math.degrees(hd[0])), math.sqrt(sum(c * c for c in sg)), chi2]
    ok = True
    print("  comparison with the known Table 1 answer (docs/inverse.md):")
    for (name, want, tol), g in zip(TABLE1, got):
        agree = abs(g - want) <= tol
        ok &= agree
        print(f"    {name:20s} baseline {g:12.4f}  known {want:10.3f}  diff {g - want:+.4f}  {'agrees' if agree else 'DIFFERS'} (tol {tol})")
    print(f"  Table 1: {'the baseline reproduces the known answer' if ok else 'DIFFERS from the known answer'}")
    return ok


def compare_truth(case, sp, hd, sg):
    truth = case.get("truth")
    if not truth:
        return
    parts = []
    if "speeds" in truth:
        parts.append("speeds " + ", ".join(f"{g - t:+.3f}" for g, t in zip(sp, truth["speeds"])) + " m/s")
    if "headings" in truth:
        parts.append("headings " + ", ".join(f"{wrap_deg(math.degrees(g) - t):+.3f}" for g, t in zip(hd, truth["headings"])) + " deg")
    print("  minus [truth]: " + "; ".join(parts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cases", nargs="*", help="case files (default: cases/*.toml)")
    ap.add_argument("--runs", type=int, default=20, help="timed runs per case (>= 20; default 20)")
    args = ap.parse_args(argv)
    if args.runs < 20:
        ap.error("--runs must be at least 20")
    root = pathlib.Path(__file__).resolve().parent.parent
    paths = [pathlib.Path(p) for p in args.cases] or sorted((root / "cases").glob("*.toml"))
    print(f"scipy baseline: numpy {np.__version__}, scipy {__import__('scipy').__version__}, Python {sys.version.split()[0]}")
    print("translational formulation; angular velocities are not part of it and are skipped")
    table1_ok = None
    for path in paths:
        stem = path.stem
        print(f"\n== {stem} ({path})")
        case = tomllib.loads(path.read_text())
        try:
            prob = Problem(case)
        except Unsupported as e:
            print(f"  skipped: {e}")
            continue
        best = prob.solve()  # warm-up
        ms = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            best = prob.solve()
            ms.append((time.perf_counter() - t0) * 1e3)
        sp, hd, sg, chi2, med = report(path, prob, best, ms)
        compare_truth(case, sp, hd, sg)
        if stem == "seed-table1":
            table1_ok = compare_table1(sp, hd, sg, chi2)
        print(f"baseline_ms {stem} {med:.3f}")
    if table1_ok is False:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
