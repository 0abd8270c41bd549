#!/usr/bin/env python3
"""Replay a `diametral export mjcf` directory in MuJoCo and compare with the project.

    python3 tools/mujoco/replay.py RUN_DIR [--until T] [--load-only]

RUN_DIR holds robot.xml, schedule.csv and expected.json (see its README.md). The script
loads the model, sets the keyframe `start`, feeds the leg servos the schedule's targets
(linearly interpolated between rows; at an event instant the later row, i.e. the new
mode), steps MuJoCo to the end of the run (or T seconds) and writes into RUN_DIR:

* mujoco_trajectory.csv: every 0.5 ms the centre (project frame: z forward, y up), core
  angle, velocities, leg protrusions and the normal force on every leg end and the core;
* mujoco_compare.json: per cycle the centre at the end of Phase I, the speed before braking,
  the touchdown time and the Phase II apex, each with the project's value; the largest
  deviation of the centre path; the final position; every contact the project did not
  schedule (free leg ends, the core), every lift-off of a scheduled contact (its end more
  than 0.5 mm above the ground; smaller separations above 0.01 mm are listed apart) and the
  slip of each scheduled contact (the sliding of the sphere's material point at the contact);
* mujoco_compare.svg: the two centre paths and the deviation over time.

`--load-only` loads the model, sets the keyframe, runs mj_forward and reports MuJoCo's
warnings (exit 1 if there are any). Exit codes: 0 done, 1 warnings in --load-only, 2 bad
input.
"""

import argparse
import csv
import json
import math
import os
import sys
import time

import numpy as np
import mujoco

# A scheduled contact may start or end this much earlier or later than the project says
# before it counts as unscheduled (MuJoCo's touchdowns differ by a fraction of a ms).
GUARD_S = 1e-3
# A scheduled contact end counts as lifted off when its sphere's lowest point rises this far
# above the ground: well above what the servos' compliance under a transition impulse
# allows (impulse / kv, about 0.07 mm for the paper's robot; feasible-72's contacts separate
# by up to 0.14 mm just after touchdown), well below the hops of a gait whose touchdown
# needs the ground to pull (four-legs at 0.145 m/s: 2.4 mm).
LIFT_HEIGHT_M = 5e-4
# Smaller separations above this height are listed too, as `separations`.
SEPARATION_M = 1e-5
# A scheduled contact counts as slipping when its contact point slides this far.
SLIP_M = 1e-5
TRAJECTORY_EVERY_S = 5e-4


def fail(msg):
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(2)


def load_run(run_dir):
    paths = {k: os.path.join(run_dir, f) for k, f in
             [("model", "robot.xml"), ("schedule", "schedule.csv"), ("expected", "expected.json")]}
    for k, p in paths.items():
        if not os.path.isfile(p):
            fail(f"{run_dir}: not a `diametral export mjcf` directory (missing {os.path.basename(p)})")
    with open(paths["expected"]) as f:
        expected = json.load(f)
    with open(paths["schedule"], newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    n = expected["legs"]
    cols = {name: i for i, name in enumerate(header)}
    try:
        t = np.array([float(r[cols["t_s"]]) for r in body])
        targets = np.array([[float(r[cols[f"leg{k}_target_m"]]) for k in range(1, n + 1)] for r in body])
        rates = np.array([[float(r[cols[f"leg{k}_target_rate_mps"]]) for k in range(1, n + 1)] for r in body])
        center = np.array([[float(r[cols["center_z_m"]]), float(r[cols["center_y_m"]])] for r in body])
        angle = np.array([float(r[cols["core_angle_rad"]]) for r in body])
    except (KeyError, ValueError) as e:
        fail(f"{paths['schedule']}: bad schedule ({e})")
    if len(t) < 2 or np.any(np.diff(t) < 0):
        fail(f"{paths['schedule']}: times must be non-decreasing with at least two rows")
    try:
        model = mujoco.MjModel.from_xml_path(paths["model"])
    except Exception as e:  # MuJoCo raises ValueError with the parser's message
        fail(f"{paths['model']}: {e}")
    return model, expected, dict(t=t, targets=targets, rates=rates, center=center, angle=angle)


def warnings_of(data):
    names = [w for w in dir(mujoco.mjtWarning) if w.startswith("mjWARN_")]
    out = {}
    for name in names:
        i = int(getattr(mujoco.mjtWarning, name))
        if i < len(data.warning) and data.warning[i].number > 0:
            out[name] = int(data.warning[i].number)
    return out


def interpolate(t_rows, values, t):
    """Piecewise-linear in time; at a repeated time (an event) the later row wins."""
    i = np.searchsorted(t_rows, t, side="right") - 1
    i = np.clip(i, 0, len(t_rows) - 2)
    dt = t_rows[i + 1] - t_rows[i]
    f = np.where(dt > 0, (t - t_rows[i]) / np.where(dt > 0, dt, 1.0), 0.0).clip(0.0, 1.0)
    return values[i] + f[:, None] * (values[i + 1] - values[i]) if values.ndim == 2 else \
        values[i] + f * (values[i + 1] - values[i])


def runs(mask):
    """Start and end indices (end exclusive) of the True runs of a boolean array."""
    if mask.size == 0:
        return []
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def replay(model, expected, sched, until):
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "start")
    mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    n = expected["legs"]
    ends = 2 * n
    dt = model.opt.timestep
    t_end = expected["end_time_s"] if until is None else min(until, expected["end_time_s"])
    steps = int(math.floor((t_end - data.time) / dt + 1e-9))
    sensor = {}
    for e in range(1, ends + 1):
        sensor[e] = model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"end{e}")]
    core_sensor = model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, "core")]
    sensor_order = [sensor[e] for e in range(1, ends + 1)] + [core_sensor]
    nq = model.nq
    time_s = np.empty(steps)
    qpos = np.empty((steps, nq))
    qvel = np.empty((steps, nq))
    force = np.empty((steps, ends + 1), dtype=np.float32)
    chunk = 20000
    wall = time.time()
    for c0 in range(0, steps, chunk):
        c1 = min(steps, c0 + chunk)
        # The control of a step is the target at its start time.
        ts = data.time + dt * np.arange(c1 - c0)
        pos = interpolate(sched["t"], sched["targets"], ts)
        vel = interpolate(sched["t"], sched["rates"], ts)
        ctrl = np.empty((c1 - c0, 2 * n))
        ctrl[:, 0::2] = pos
        ctrl[:, 1::2] = vel
        for i in range(c1 - c0):
            data.ctrl[:] = ctrl[i]
            mujoco.mj_step(model, data)
            k = c0 + i
            time_s[k] = data.time
            qpos[k] = data.qpos
            qvel[k] = data.qvel
            force[k] = data.sensordata[sensor_order]
    wall = time.time() - wall
    return dict(time=time_s, qpos=qpos, qvel=qvel, force=force, wall_s=wall, steps=steps,
                warnings=warnings_of(data), dt=dt)


def tips(expected, qpos):
    """Centres of the 2N end spheres (forward, height) at every step, from the joint values."""
    rb = expected["config"]["robot"]
    n, r, length = rb["legs"], rb["core_radius_m"], rb["leg_length_m"]
    phi = math.pi / n
    x, z, psi = qpos[:, 0], qpos[:, 1], qpos[:, 2]
    out = np.empty((qpos.shape[0], 2 * n, 2))
    for k in range(n):
        p = qpos[:, 3 + k]
        a = psi + k * phi
        ux, uz = np.cos(a), np.sin(a)
        out[:, k, 0] = x + (r + p) * ux
        out[:, k, 1] = z + (r + p) * uz
        out[:, k + n, 0] = x - (length - r - p) * ux
        out[:, k + n, 1] = z - (length - r - p) * uz
    return out


def analyse(expected, sched, sim):
    t = sim["time"]
    q = sim["qpos"]
    v = sim["qvel"]
    force = sim["force"]
    n = expected["legs"]
    ends = 2 * n
    tip_r = expected["mujoco"]["tip_radius_m"]
    tip = tips(expected, q)
    # Height of each sphere's lowest point above the ground plane (which lies tip_r below 0).
    clearance = tip[:, :, 1]
    touching = force[:, :ends] > 0.0
    t_last = t[-1] if len(t) else 0.0

    def at(ts):
        return int(np.clip(np.searchsorted(t, ts) - 1, 0, len(t) - 1))

    # Scheduled contacts, clipped to the replayed span.
    scheduled = np.zeros_like(touching)
    contacts = []
    for c in expected["contacts"]:
        if c["t_on_s"] - GUARD_S > t_last:
            continue
        e = c["end"] - 1
        lo, hi = c["t_on_s"] - GUARD_S, c["t_off_s"] + GUARD_S
        scheduled[(t >= lo) & (t <= hi), e] = True
        contacts.append(c)
    # Contacts nobody scheduled: a free leg end or the core on the ground.
    unscheduled = []
    for e in range(ends):
        for a, b in runs(touching[:, e] & ~scheduled[:, e]):
            unscheduled.append(dict(kind="free_leg_end", end=e + 1, t_start_s=float(t[a]),
                                    t_end_s=float(t[b - 1]), peak_force_n=float(force[a:b, e].max())))
    for a, b in runs(force[:, ends] > 0.0):
        unscheduled.append(dict(kind="core", end=None, t_start_s=float(t[a]), t_end_s=float(t[b - 1]),
                                peak_force_n=float(force[a:b, ends].max())))
    unscheduled.sort(key=lambda u: u["t_start_s"])
    # Lift-offs and slip of the scheduled contacts: from the first touch within the window to
    # the scheduled lift-off (minus the guard).
    lift_offs, separations, slips, missing = [], [], [], []
    psi = q[:, 2]
    for c in contacts:
        e = c["end"] - 1
        lo = c["t_on_s"] - GUARD_S
        hi = min(c["t_off_s"] - GUARD_S, t_last)
        window = np.flatnonzero((t >= lo) & (t <= hi))
        if window.size == 0:
            continue
        touched = window[touching[window, e]]
        if touched.size == 0:
            missing.append(dict(end=c["end"], t_on_s=c["t_on_s"], t_off_s=c["t_off_s"]))
            continue
        first = touched[0]
        span = np.arange(first, window[-1] + 1)
        for a, b in runs(clearance[span, e] > SEPARATION_M):
            top = float(clearance[span[a]:span[b - 1] + 1, e].max())
            rec = dict(end=c["end"], t_start_s=float(t[span[a]]), t_end_s=float(t[span[b - 1]]),
                       max_height_m=top, scheduled_from_s=c["t_on_s"], scheduled_until_s=c["t_off_s"])
            (lift_offs if top > LIFT_HEIGHT_M else separations).append(rec)
        # Slip: motion of the sphere's material point at the contact (centre + rolling).
        on = span[touching[span, e]]
        slide = (tip[on, e, 0] - tip[first, e, 0]) + tip_r * (psi[on] - psi[first])
        drift = tip[on, e, 0] - c["ground_z_m"]
        slips.append(dict(end=c["end"], t_on_s=c["t_on_s"], t_off_s=c["t_off_s"],
                          first_touch_s=float(t[first]),
                          max_slip_m=float(np.abs(slide).max()) if on.size else 0.0,
                          max_offset_from_ground_point_m=float(np.abs(drift).max()) if on.size else 0.0))
    # Per cycle.
    cycles = []
    for cy in expected["cycles"]:
        t1 = cy["phase1_end_s"]
        if t1 > t_last:
            break
        i = at(t1)
        rec = dict(index=cy["index"],
                   center_at_phase1_end_m=[float(q[i, 0]), float(q[i, 1])],
                   expected_center_at_phase1_end_m=cy["center_at_phase1_end_m"],
                   speed_before_braking_mps=float(math.hypot(v[i, 0], v[i, 1])),
                   expected_speed_before_braking_mps=cy["speed_before_braking_mps"])
        rec["center_at_phase1_end_error_m"] = float(math.hypot(
            q[i, 0] - cy["center_at_phase1_end_m"][0], q[i, 1] - cy["center_at_phase1_end_m"][1]))
        # Touchdown: the landing end's first contact after braking.
        le = cy["landing_end"] - 1
        after = np.flatnonzero((t > t1 + GUARD_S) & touching[:, le])
        td = float(t[after[0]]) if after.size else None
        rec["touchdown_s"] = td
        rec["expected_touchdown_s"] = cy["touchdown_s"]
        rec["touchdown_error_s"] = (td - cy["touchdown_s"]) if (td is not None and cy["touchdown_s"] is not None) else None
        stop = after[0] if after.size else len(t)
        seg = np.arange(i, stop)
        if seg.size:
            j = seg[np.argmax(q[seg, 1])]
            rec["phase2_apex_height_m"] = float(q[j, 1])
            rec["phase2_apex_s"] = float(t[j])
        rec["expected_phase2_apex_height_m"] = cy["phase2_apex_height_m"]
        rec["expected_phase2_apex_s"] = cy["phase2_apex_s"]
        cycles.append(rec)
    # Centre path against the project's.
    ref = interpolate(sched["t"], sched["center"], t)
    dev = np.hypot(q[:, 0] - ref[:, 0], q[:, 1] - ref[:, 1])
    k = int(np.argmax(dev)) if dev.size else 0
    start = expected["start_center_m"]
    final_exp = interpolate(sched["t"], sched["center"], np.array([t_last]))[0]
    travel = final_exp[0] - start[0]
    final = dict(t_s=float(t_last), center_m=[float(q[-1, 0]), float(q[-1, 1])],
                 expected_center_m=[float(final_exp[0]), float(final_exp[1])],
                 forward_error_m=float(q[-1, 0] - final_exp[0]),
                 relative_to_travel=float(abs(q[-1, 0] - final_exp[0]) / travel) if travel > 0 else None,
                 relative_to_position=float(abs(q[-1, 0] - final_exp[0]) / abs(final_exp[0])) if final_exp[0] else None)
    max_slip = max((s["max_slip_m"] for s in slips), default=0.0)
    return dict(
        cycles=cycles,
        max_center_deviation=dict(value_m=float(dev[k]) if dev.size else 0.0, t_s=float(t[k]) if dev.size else 0.0),
        final=final,
        unscheduled_contacts=unscheduled,
        lift_offs=lift_offs,
        separations=separations,
        missing_contacts=missing,
        slip=slips,
        summary=dict(unscheduled_contacts=len(unscheduled), lift_offs=len(lift_offs),
                     separations=len(separations),
                     max_separation_m=max((x["max_height_m"] for x in separations), default=0.0),
                     missing_contacts=len(missing), max_slip_m=max_slip,
                     slipping_contacts=sum(1 for s in slips if s["max_slip_m"] > SLIP_M)),
    ), dev, ref


def write_trajectory(path, expected, sim):
    n = expected["legs"]
    t, q, v, f = sim["time"], sim["qpos"], sim["qvel"], sim["force"]
    every = max(1, int(round(TRAJECTORY_EVERY_S / sim["dt"])))
    idx = np.arange(every - 1, len(t), every)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["t_s", "center_z_m", "center_y_m", "core_angle_rad", "center_vz_mps", "center_vy_mps",
                    "core_spin_rps"] + [f"leg{k}_m" for k in range(1, n + 1)]
                   + [f"end{e}_force_n" for e in range(1, 2 * n + 1)] + ["core_force_n"])
        for i in idx:
            w.writerow([repr(float(t[i]))] + [repr(float(x)) for x in q[i, :3]] + [repr(float(x)) for x in v[i, :3]]
                       + [repr(float(x)) for x in q[i, 3:]] + [repr(float(x)) for x in f[i]])


def write_svg(path, sim, ref, dev, result):
    t, q = sim["time"], sim["qpos"]
    every = max(1, len(t) // 2000)
    z, y, rz, ry = q[::every, 0], q[::every, 1], ref[::every, 0], ref[::every, 1]
    w, h = 900, 560
    top_h = 300
    zmin, zmax = min(z.min(), rz.min()), max(z.max(), rz.max())
    ymin, ymax = min(y.min(), ry.min()), max(y.max(), ry.max())
    pad = 0.05 * max(zmax - zmin, 1e-9)
    zmin, zmax = zmin - pad, zmax + pad
    ypad = 0.1 * max(ymax - ymin, 1e-6)
    ymin, ymax = ymin - ypad, ymax + ypad

    def px(zz, yy):
        return 60 + (zz - zmin) / (zmax - zmin) * (w - 80), 30 + (ymax - yy) / (ymax - ymin) * (top_h - 50)

    def poly(zs, ys, colour, dash=""):
        pts = " ".join(f"{a:.2f},{b:.2f}" for a, b in (px(a, b) for a, b in zip(zs, ys)))
        return f'<polyline fill="none" stroke="{colour}" stroke-width="1.5" {dash} points="{pts}"/>'

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">',
           '<rect width="100%" height="100%" fill="white"/>',
           f'<text x="60" y="18">centre path: diametral (black, dashed) and MuJoCo (red); height {ymin:.4f} to {ymax:.4f} m, forward {zmin:.3f} to {zmax:.3f} m</text>',
           poly(rz, ry, "black", 'stroke-dasharray="6,3"'), poly(z, y, "#c03030")]
    for u in result["unscheduled_contacts"]:
        i = int(np.clip(np.searchsorted(t, u["t_start_s"]), 0, len(t) - 1))
        a, b = px(q[i, 0], q[i, 1])
        out.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="4" fill="none" stroke="#d08000"><title>unscheduled {u["kind"]} {u["end"]} at {u["t_start_s"]:.4f} s</title></circle>')
    for lo in result["lift_offs"]:
        i = int(np.clip(np.searchsorted(t, lo["t_start_s"]), 0, len(t) - 1))
        a, b = px(q[i, 0], q[i, 1])
        out.append(f'<rect x="{a - 3:.1f}" y="{b - 3:.1f}" width="6" height="6" fill="#3060c0"><title>lift-off of end {lo["end"]} at {lo["t_start_s"]:.4f} s</title></rect>')
    # Deviation over time.
    d = dev[::every]
    tt = t[::every]
    dmax = max(float(d.max()) if d.size else 0.0, 1e-9)
    y0, y1 = top_h + 40, h - 30
    pts = " ".join(f"{60 + (a - tt[0]) / max(tt[-1] - tt[0], 1e-9) * (w - 80):.2f},{y1 - b / dmax * (y1 - y0):.2f}" for a, b in zip(tt, d))
    out.append(f'<text x="60" y="{top_h + 25}">deviation of the MuJoCo centre from the project\'s: 0 to {dmax * 1e3:.4f} mm over 0 to {tt[-1]:.3f} s</text>')
    out.append(f'<line x1="60" y1="{y1}" x2="{w - 20}" y2="{y1}" stroke="#888"/>')
    out.append(f'<polyline fill="none" stroke="#204080" stroke-width="1.2" points="{pts}"/>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", help="a `diametral export mjcf` output directory")
    ap.add_argument("--until", type=float, default=None, help="stop after T seconds of the run")
    ap.add_argument("--load-only", action="store_true", help="load, set the keyframe, report warnings")
    args = ap.parse_args()
    if args.until is not None and not (math.isfinite(args.until) and args.until > 0):
        fail(f"--until {args.until}: must be a positive number of seconds")
    model, expected, sched = load_run(args.run_dir)
    if args.load_only:
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "start"))
        mujoco.mj_forward(model, data)
        for _ in range(10):
            data.ctrl[:] = np.ravel(np.column_stack([sched["targets"][0], sched["rates"][0]]))
            mujoco.mj_step(model, data)
        w = warnings_of(data)
        print(json.dumps(dict(mujoco_version=mujoco.__version__, nq=model.nq, nu=model.nu, ngeom=model.ngeom,
                              nsensor=model.nsensor, warnings=w)))
        sys.exit(1 if w else 0)
    sim = replay(model, expected, sched, args.until)
    result, dev, ref = analyse(expected, sched, sim)
    compare = dict(tool="tools/mujoco/replay.py", mujoco_version=mujoco.__version__,
                   exported_by=expected["tool"], project_feasible=expected["feasible"],
                   project_failed_checks=expected["failed_checks"],
                   replayed_until_s=float(sim["time"][-1]) if sim["steps"] else 0.0,
                   steps=sim["steps"], timestep_s=sim["dt"], wall_s=round(sim["wall_s"], 3),
                   warnings=sim["warnings"],
                   thresholds=dict(guard_s=GUARD_S, lift_height_m=LIFT_HEIGHT_M,
                                   separation_m=SEPARATION_M, slip_m=SLIP_M))
    compare.update(result)
    write_trajectory(os.path.join(args.run_dir, "mujoco_trajectory.csv"), expected, sim)
    with open(os.path.join(args.run_dir, "mujoco_compare.json"), "w") as fh:
        json.dump(compare, fh, indent=2)
        fh.write("\n")
    write_svg(os.path.join(args.run_dir, "mujoco_compare.svg"), sim, ref, dev, result)
    s = result["summary"]
    f = result["final"]
    print(f"replayed {compare['replayed_until_s']:.6f} s ({sim['steps']} steps) in {sim['wall_s']:.1f} s; "
          f"final forward error {f['forward_error_m'] * 1e3:.4f} mm ({(f['relative_to_travel'] or 0) * 100:.4f} % of the travel); "
          f"max centre deviation {result['max_center_deviation']['value_m'] * 1e3:.4f} mm; "
          f"unscheduled contacts {s['unscheduled_contacts']}, lift-offs {s['lift_offs']} "
          f"(> {LIFT_HEIGHT_M * 1e3:g} mm; smaller separations {s['separations']}, up to {s['max_separation_m'] * 1e3:.3f} mm), "
          f"missing contacts {s['missing_contacts']}, max slip {s['max_slip_m'] * 1e6:.2f} um")
    print(f"wrote {os.path.join(args.run_dir, 'mujoco_compare.json')}, mujoco_trajectory.csv, mujoco_compare.svg")


if __name__ == "__main__":
    main()
