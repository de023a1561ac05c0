#!/usr/bin/env python3
"""A scipy peer of the Rust walker, for the cost comparison of docs/performance.md.

The same physics as src/mechanics/dynamics.rs and src/mechanics/gait.rs (the Cartesian formulation of
the model spec): a point mass on two massless spring-damper legs with rolling
hemispherical feet, touchdown of the swing leg at the impact angle with Hof-style
lateral placement on the extrapolated CoM plus the step offset, liftoff at zero leg
force, apex at v_z = 0, push-off by a rest-length ramp of the trailing leg in double
support, and (by default) the same per-step LQR feedback at every apex, with the
gains, the orbit's apex state and its control read from the JSON that
`cargo run --release --example orbit_json` prints.

Integration: scipy.integrate.solve_ivp, method DOP853, terminal `events=` for
touchdown / liftoff / apex / falls (direction -1: each function falls through zero
when its event fires, as in the Rust), restarted at every event from the event's
state, outputs (per-foot and total GRF) at 1 kHz through `t_eval` (dense output),
on a still deck, the same free-running walk as the Rust `Walker::run(10 s, 1 ms)`.

It prints the agreement with the Rust walker's own samples (in the JSON) and the
CPU time (time.process_time) per simulated second, and writes both as JSON (--out).
"""

import argparse
import json
import math
import sys
import time

import numpy as np
import scipy
from scipy.integrate import DOP853, solve_ivp

LEFT, RIGHT = 0, 1
# State layout (src/mechanics/dynamics.rs, ix): r (0..3), v (3..6), feet (6, 7) and (8, 9),
# damper loss, push-off work, deck work.
N = 13
FOOT = (6, 8)
# src/mechanics/gait.rs COLLAPSE_FRACTION; the control limits of balance::tuning::StepControl (an older full-state design: the peer runs the passive walker).
COLLAPSE_FRACTION = 0.5
CONTROL_LIMIT = (0.15, 0.08, 0.25)


def mirror_sign(leg):
    return -1.0 if leg == LEFT else 1.0


def other(leg):
    return 1 - leg


class Phase:
    """src/mechanics/gait.rs Phase: contact, push (leg, t0, rate) or None, swing leg, apex armed."""

    def __init__(self, stance, push_enabled):
        self.contact = [False, False]
        self.contact[stance] = True
        self.push = None
        self.swing = other(stance)
        self.apex_armed = False
        self.push_enabled = push_enabled

    def single_stance(self):
        if self.contact == [True, False]:
            return LEFT
        if self.contact == [False, True]:
            return RIGHT
        return None


class Walker:
    def __init__(self, spec, feedback=True):
        p = spec["params"]
        self.m, self.k, self.c = p["m"], p["k"], p["c"]
        self.l0, self.R, self.g = p["l0"], p["R"], p["g"]
        self.omega0 = math.sqrt(self.g / self.l0)
        self.weight = self.m * self.g
        fb = spec["feedback"]
        self.feedback = fb if (feedback and fb is not None) else None
        if self.feedback is not None:
            self.gain = np.array(fb["gain"])
            self.s_star = np.array(fb["s_star"])
            self.u_star = np.array(fb["u_star"])
            self.active = fb["active"]
        o = spec["control"]
        self.orbit_control = (o["alpha"], o["step_offset"], o["push_rate"])
        start = spec["start"]
        self.t = start["t"]
        self.y = list(start["y"])
        self.path_y = start["path_y"]
        self.phase = Phase(RIGHT, p["push_off"])
        self.steps = 0
        self.liftoff_loss = 0.0
        self.control = self.control_at_apex(RIGHT)
        self.start_control_diff = max(abs(a - b) for a, b in zip(self.control, start["control"]))

    # --- dynamics (src/mechanics/dynamics.rs leg_state and rhs) ------------------------------
    def leg(self, t, y, i, push):
        """Leg force, GRF and foot velocity of leg i in contact (still deck)."""
        R = self.R
        f = FOOT[i]
        dx, dy, dz = y[0] - y[f], y[1] - y[f + 1], y[2] - R
        l = math.sqrt(dx * dx + dy * dy + dz * dz)
        ux, uy, uz = dx / l, dy / l, dz / l
        wx, wy, wz = y[3], y[4], y[5]
        ratio = R / l
        den = 1.0 + ratio * uz
        rw = ratio * wz
        ddx, ddy, ddz = (wx + ux * rw) / den, (wy + uy * rw) / den, (wz + uz * rw) / den
        ldot = ux * ddx + uy * ddy + uz * ddz
        if push is not None and push[0] == i:
            rest, rate = self.l0 + push[2] * (t - push[1]), push[2]
        else:
            rest, rate = self.l0, 0.0
        force = self.k * (rest - l) - self.c * ldot
        s = force / (l + R * uz)
        return l, ldot, rest, rate, force, dx * s, dy * s, (dz + R) * s, wx - ddx, wy - ddy

    def make_rhs(self):
        contact = tuple(self.phase.contact)
        push = self.phase.push
        m, g, k, c = self.m, self.g, self.k, self.c
        legs = [i for i in (LEFT, RIGHT) if contact[i]]
        leg = self.leg

        def rhs(t, y):
            y = y.tolist()
            dy = [y[3], y[4], y[5], 0.0, 0.0, -g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            fx = fy = fz = damper = pushp = 0.0
            for i in legs:
                l, ldot, rest, rate, _, gx, gy, gz, cvx, cvy = leg(t, y, i, push)
                fx += gx
                fy += gy
                fz += gz
                damper += c * ldot * ldot
                pushp += k * (rest - l) * rate
                dy[FOOT[i]] = cvx
                dy[FOOT[i] + 1] = cvy
            dy[3] = fx / m
            dy[4] = fy / m
            dy[5] = fz / m - g
            dy[10] = damper
            dy[11] = pushp
            # dy[12]: work of the GRF on the deck's motion, 0 on a still deck.
            return np.array(dy)

        return rhs

    def grf_samples(self, ts, ys):
        """Per-foot GRF at sample times (vectorised; ys is N x n), the phase in force."""
        out = np.zeros((2, 3, ts.size))
        push = self.phase.push
        R = self.R
        for i in (LEFT, RIGHT):
            if not self.phase.contact[i]:
                continue
            f = FOOT[i]
            dx, dy, dz = ys[0] - ys[f], ys[1] - ys[f + 1], ys[2] - R
            l = np.sqrt(dx * dx + dy * dy + dz * dz)
            ux, uy, uz = dx / l, dy / l, dz / l
            ratio = R / l
            den = 1.0 + ratio * uz
            rw = ratio * ys[5]
            ldot = (ux * (ys[3] + ux * rw) + uy * (ys[4] + uy * rw) + uz * (ys[5] + uz * rw)) / den
            rest = self.l0 + push[2] * (ts - push[1]) if (push is not None and push[0] == i) else self.l0
            s = (self.k * (rest - l) - self.c * ldot) / (l + R * uz)
            out[i, 0], out[i, 1], out[i, 2] = dx * s, dy * s, (dz + R) * s
        return out

    # --- events (src/mechanics/gait.rs armed_events, event_value, apply_event) ---------------
    def armed_events(self):
        ph = self.phase
        alpha = self.control[0]
        R, l0 = self.R, self.l0
        push = ph.push
        events = []

        def ev(name, fn):
            fn.terminal = True
            fn.direction = -1.0
            events.append((name, fn))

        ev(("fall", "com_below_feet"), lambda t, y: y[2] - R)
        for i in (LEFT, RIGHT):
            if ph.contact[i]:
                ev(("liftoff", i), lambda t, y, i=i: self.leg(t, y.tolist(), i, push)[4])
                ev(("fall", i), lambda t, y, i=i: self.leg(t, y.tolist(), i, push)[0] - COLLAPSE_FRACTION * l0)
        if ph.swing is not None:
            h = l0 * math.cos(alpha) + R
            ev(("touchdown", ph.swing), lambda t, y: y[2] - h)
        if ph.apex_armed:
            stance = ph.single_stance()
            if stance is not None:
                ev(("apex", stance), lambda t, y: y[5])
        return events

    def apply(self, event, t, y):
        kind, leg = event
        ph = self.phase
        if kind == "fall":
            raise RuntimeError(f"the walker fell at t = {t:.6f} s ({leg})")
        if kind == "touchdown":
            stance = other(leg)
            alpha, b, rate = self.control
            reach = self.l0 * math.sin(alpha)
            lateral = y[4] / self.omega0 - mirror_sign(leg) * b
            psi = math.asin(max(-1.0, min(1.0, lateral / reach)))
            y[FOOT[leg]] = y[0] + reach * math.cos(psi)
            y[FOOT[leg] + 1] = y[1] + reach * math.sin(psi)
            ph.contact[leg] = True
            ph.swing = None
            if ph.contact[stance]:
                ph.apex_armed = False
                if ph.push_enabled:
                    ph.push = (stance, t, rate)
            else:
                ph.apex_armed = True
        elif kind == "liftoff":
            l, _, rest = self.leg(t, y, leg, ph.push)[:3]
            self.liftoff_loss += 0.5 * self.k * (l - rest) ** 2
            ph.contact[leg] = False
            if ph.push is not None and ph.push[0] == leg:
                ph.push = None
            if ph.contact[other(leg)]:
                ph.apex_armed = True
                ph.swing = None
            else:
                ph.apex_armed = False
                ph.swing = other(leg)
        elif kind == "apex":
            ph.apex_armed = False
            ph.swing = other(leg)
            self.steps += 1
            self.control = self.control_at_apex(leg)

    def control_at_apex(self, stance):
        """src/balance/step_control.rs Feedback::control of the apex state (src/walker/mod.rs ApexRecord)."""
        if self.feedback is None:
            return self.orbit_control
        y = self.y
        sign = mirror_sign(stance)
        f = FOOT[stance]
        s = np.array([y[0] - y[f], sign * (y[1] - y[f + 1]), y[2] - self.R, y[3], sign * y[4],
                      sign * (y[f + 1] - self.path_y)])
        du = self.gain @ (s - self.s_star)
        u = self.u_star.copy()
        for j in range(3):
            if self.active[j]:
                u[j] -= min(max(du[j], -CONTROL_LIMIT[j]), CONTROL_LIMIT[j])
        return tuple(u)

    # --- the walk -------------------------------------------------------------------
    def walk(self, duration, sample_dt, rtol, atol, method=DOP853):
        """Walks `duration` from the start, restarting solve_ivp at every event; returns
        the sample times, the per-foot GRF there (2 x 3 x n) and statistics."""
        t_end = self.t + duration
        count = int(math.floor(duration / sample_dt + 1e-9))
        t_eval = self.t + np.arange(1, count + 1) * sample_dt
        ts_all, grf_all = [], []
        nfev = segments = 0
        events_seen = []
        i0 = 0
        while self.t < t_end:
            armed = self.armed_events()
            fns = [fn for _, fn in armed]
            sol = solve_ivp(self.make_rhs(), (self.t, t_end), np.array(self.y), method=method,
                            t_eval=t_eval[i0:], events=fns, rtol=rtol, atol=atol)
            segments += 1
            nfev += sol.nfev
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {self.t}: {sol.message}")
            if sol.t.size:
                ts_all.append(sol.t)
                grf_all.append(self.grf_samples(sol.t, sol.y))
                i0 += sol.t.size
            if sol.status == 1:
                fired = [j for j, te in enumerate(sol.t_events) if te.size]
                # The earliest terminal event (there is one unless two coincide exactly).
                j = min(fired, key=lambda j: sol.t_events[j][0])
                te = float(sol.t_events[j][0])
                y = sol.y_events[j][0].tolist()
                self.t, self.y = te, y
                self.apply(armed[j][0], te, y)
                events_seen.append((te, armed[j][0]))
            else:
                self.t = t_end
                # The final state: the last sample is at t_end when duration is a
                # multiple of sample_dt; the integrator's end state is not returned
                # by solve_ivp with t_eval, and nothing follows.
                break
        ts = np.concatenate(ts_all)
        grf = np.concatenate(grf_all, axis=2)
        return ts, grf, {"nfev": nfev, "segments": segments, "events": events_seen}


class CountingDOP853(DOP853):
    """DOP853 that counts its accepted and rejected steps (statistics run only)."""

    accepted = 0
    attempts = 0

    def _step_impl(self):
        ok, msg = super()._step_impl()
        CountingDOP853.accepted += 1
        return ok, msg

    def _estimate_error_norm(self, K, h, scale):
        CountingDOP853.attempts += 1
        return super()._estimate_error_norm(K, h, scale)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", required=True, help="output of `cargo run --release --example orbit_json`")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--sample-dt", type=float, default=1e-3)
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument("--repeat", type=int, default=10, help="timed walks (the median is reported)")
    ap.add_argument("--open-loop", action="store_true", help="no apex feedback (the orbit's control throughout)")
    ap.add_argument("--out", help="write the results as JSON here")
    args = ap.parse_args()
    with open(args.json) as f:
        spec = json.load(f)
    feedback = not args.open_loop

    # Agreement with the Rust walker's samples (every 10th 1 kHz sample of its run).
    w = Walker(spec, feedback)
    CountingDOP853.accepted = CountingDOP853.attempts = 0
    ts, grf, stats = w.walk(args.duration, args.sample_dt, args.rtol, args.atol, method=CountingDOP853)
    ref = spec["reference"]
    every = ref["every"]
    bw = w.weight
    rows = [r for r in ref["samples"] if r["t"] <= args.duration + 1e-12]
    idx = np.array([r["n"] - 1 for r in rows])
    assert np.all(np.abs(ts[idx] - np.array([r["t"] for r in rows])) == 0.0), "sample times differ"
    tot = grf.sum(axis=0)

    def worst(t_max, which):
        sel = [k for k, r in enumerate(rows) if r["t"] <= t_max + 1e-12]
        ii = idx[sel]
        if which == "vertical":
            peer = tot[2, ii]
            rust = np.array([rows[k]["grf"][2] for k in sel])
        else:
            peer = np.concatenate([grf[0][:, ii], grf[1][:, ii]], axis=1)
            rust = np.concatenate([np.array([rows[k]["left"] for k in sel]).T,
                                   np.array([rows[k]["right"] for k in sel]).T], axis=1)
        return float(np.max(np.abs(peer - rust)) / bw)

    agree = {
        "vertical_total_2s_bw": worst(2.0, "vertical"),
        "per_foot_all_axes_2s_bw": worst(2.0, "feet"),
        "vertical_total_full_bw": worst(args.duration, "vertical"),
        "per_foot_all_axes_full_bw": worst(args.duration, "feet"),
    }
    rust_steps = rows[-1]["steps"]
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}")
    print(f"peer: DOP853 rtol {args.rtol:g} atol {args.atol:g}, {'LQR feedback as in Rust' if feedback else 'open loop'}, "
          f"{args.duration:g} s, outputs every {args.sample_dt * 1e3:g} ms")
    print(f"start control vs Rust: max |diff| {w.start_control_diff:.2e}")
    print(f"apexes: peer {w.steps}, Rust {rust_steps}; events {len(stats['events'])}, segments {stats['segments']}")
    print(f"agreement with the Rust run at {len(rows)} common times (every {every * args.sample_dt * 1e3:g} ms):")
    for key, v in agree.items():
        print(f"  max |dGRF| {key:26s} {v:.2e} BW")
    tsel = [0.25, 0.5, 1.0, 1.5, 2.0]
    for tq in tsel:
        k = min(range(len(rows)), key=lambda k: abs(rows[k]["t"] - tq))
        print(f"  t = {rows[k]['t']:.3f} s: vertical GRF Rust {rows[k]['grf'][2] / bw:.9f} BW, "
              f"scipy {tot[2, idx[k]] / bw:.9f} BW, diff {(tot[2, idx[k]] - rows[k]['grf'][2]) / bw:+.1e}")
    per_step = stats["nfev"] / max(CountingDOP853.accepted, 1)
    print(f"work per simulated second: {CountingDOP853.accepted / args.duration:.0f} accepted steps, "
          f"{(CountingDOP853.attempts - CountingDOP853.accepted) / args.duration:.1f} rejected, "
          f"{stats['nfev'] / args.duration:.0f} rhs evaluations ({per_step:.2f} per accepted step, "
          f"restarts and dense output included), {len(stats['events']) / args.duration:.1f} events")

    # Timing: whole walks from the start, CPU time of this process.
    cpu = []
    for _ in range(args.repeat):
        w = Walker(spec, feedback)
        c0 = time.process_time()
        w.walk(args.duration, args.sample_dt, args.rtol, args.atol)
        cpu.append(time.process_time() - c0)
    per_s = float(np.median(cpu)) / args.duration
    print(f"CPU per simulated second: {per_s * 1e3:.1f} ms (median of {args.repeat}; "
          f"walks of {args.duration:g} s took {', '.join(f'{c:.3f}' for c in cpu)} s)")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({
                "rtol": args.rtol, "atol": args.atol, "feedback": feedback, "duration": args.duration,
                "cpu_per_sim_second": per_s, "cpu_per_sim_second_min": min(cpu) / args.duration,
                "cpu_walks": cpu, "agreement_bw": agree,
                "accepted_steps_per_s": CountingDOP853.accepted / args.duration,
                "rejected_steps_per_s": (CountingDOP853.attempts - CountingDOP853.accepted) / args.duration,
                "rhs_per_s": stats["nfev"] / args.duration,
                "events_per_s": len(stats["events"]) / args.duration,
                "apexes": w.steps, "rust_apexes": rust_steps,
                "scipy": scipy.__version__, "numpy": np.__version__, "python": sys.version.split()[0],
            }, f, indent=1)


if __name__ == "__main__":
    main()
