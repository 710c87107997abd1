#!/usr/bin/python3
"""autocal on real data: the Yaskawa Motoman dual-arm dataset of
ctu-vras/multirobot-calibration, graded against its Leica laser tracker.

    bench/motoman/motoman_bench.py DATA_FOLDER [--autocal build/app/autocal] [--out DIR] [--faces one|all]
                                   [--lens given|free|none] [--prior LENGTH,ANGLE] [--fit REGEX]

DATA_FOLDER holds the sessions (UserData/Robots/Motoman/Dataset/leica_dataset/
*.mat of that repository, MAT v5, one N x 26 matrix `dataset` each). The data
has no licence: it is read from where you keep it and nothing of it is
written into this repository (the output folder defaults to a temporary one).

For each arm, the bench
  1. converts the sessions (all but rep_* and updated_*) into a config and a
     samples CSV: the nominal D-H chain of the robot's own description
     (loadMotoman.m), the marker faces as rig.points (`point` column), one
     `recording` per session file, the two cameras fixed to the base and given
     only as tape-measure positions and a look-at point (solver.initialize:
     auto finds their poses from the data);
  2. runs `autocal run` on it three ways: calibrated (arm and cameras),
     camera-only (the nominal arm, the cameras fitted), and calibrated with
     `validation.group_by: recording` (leave one session out);
  3. grades the marker face (or with --grade centre the end effector's
     centre) that each result predicts (`autocal predict`) against the Leica
     reflector, one similarity per session fitted from the predictions to
     the Leica points (the reflector is not a marker, and each session has
     its own tracker frame), and for the held-out sessions the same with the
     rig calibrated without them;
  4. with --fit, calibrates on some sessions only (the free-space grids,
     say) and predicts the others: their pixels, how much of their error a
     constant offset explains, and how well they fit when only the cameras'
     poses are refitted to each with the arm held (and how far that moves
     the cameras).

Needs python3-numpy and python3-scipy (Debian) to read the MAT files, and
python3-yaml to write the relocalisation's configs.
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import scipy.io
from scipy.spatial.transform import Rotation
import yaml

# The nominal kinematics of loadMotoman.m: per arm, rows [a, d, alpha, offset]
# of the standard D-H convention A = Rz(q + offset) Tz(d) Tx(a) Rx(alpha), for
# TT (the torso's link to the arm, the torso axis E fixed), S L U R B T, EE.
def dh_rows(arm):
    tt_alpha = (-15 if arm == "left" else 15) * math.pi / 180
    return [
        (0.000, -0.263, tt_alpha, -math.pi / 2),
        (0.150, 1.4159, -math.pi / 2, 0.0),
        (0.614, 0.000, math.pi, -math.pi / 2),
        (0.200, 0.000, -math.pi / 2, 0.0),
        (0.000, -0.640, math.pi / 2, 0.0),
        (0.030, 0.000, math.pi / 2, -math.pi / 2),
        (0.000, 0.200, 0.0, 0.0),
        (0.000, 0.354, 0.0, 0.0),
    ]

# The marker faces' centres in the end effector's frame (the same for both arms).
FACES = np.array([
    [0.03200057, 0, -0.04189075], [0.00989, 0.03043499, -0.04188998], [-0.02588996, 0.01880997, -0.04188993],
    [-0.02588996, -0.01880997, -0.04188993], [0.00989, -0.03043499, -0.04188998], [0.05177898, 0, -0.00988981],
    [0.01599997, 0.0492449, -0.00988998], [-0.04188998, 0.03043499, -0.00989], [-0.04188998, -0.03043499, -0.00989],
    [0.01599997, -0.0492449, -0.00988998], [0.04188998, -0.03043499, 0.00989], [0.04188998, 0.03043499, 0.00989],
    [-0.01599997, 0.0492449, 0.00988998], [-0.05177898, 0, 0.00988981], [-0.01599997, -0.0492449, 0.00988998],
    [0.02588996, -0.01880997, 0.04188993], [0.02588996, 0.01880997, 0.04188993], [-0.00989, 0.03043499, 0.04188998],
    [-0.03200057, 0, 0.04189075], [-0.00989, -0.03043499, 0.04188998]])

# The camera matrices of loadMotoman.m, per eye: fx, fy, and the two entries
# of its third column. Its K is stored transposed with respect to the images'
# axes: the first entry is the principal point's v, the second its u (the
# images are 6000 x 4000, u along the 6000).
EYES = {"right": (8185.397, 8170.401, 2009.318, 2963.960), "left": (8110.478, 8098.218, 1949.921, 2991.727)}
# Their lenses' radial distortion (loadMotoman.m's first three coefficients,
# k1 k2 k3 as OpenCV's; the rational denominator's are 0): about 2 px of
# displacement at a third of the way to the image's corner, 24 px at it. A
# radial term reads the same whichever way the axes are stored. Its
# tangential pair is left out: fitted freely on these data it comes out ten
# times smaller than the description's, and mostly of the other sign.
LENSES = {"right": (-0.021, -0.206, 0.719), "left": (-0.023, -0.213, 0.662)}
# The eyes' chains after the dataset's own camera calibration (loadMotoman.m),
# rows [a, d, alpha, offset]: used only for where each camera stands, rounded
# to 10 cm as a tape measure gives it.
EYE_CHAINS = {"right": [(0.0741, 1.8034, -2.5086, -2.7753), (0.0, -0.5670, 0.0, 0.2863)],
              "left": [(0.2315, 1.8602, 2.5486, 0.0860), (0.0, -0.4982, 0.0, -3.0618)]}

COLUMNS = {"pose": 0, "face": 1, "arm": 2, "camera": 3, "u": 4, "v": 5, "E": 6}
JOINT_COLUMNS = {"right": list(range(7, 13)), "left": list(range(13, 19))}
LEICA = slice(19, 22)
ARM_ID = {"right": 1, "left": 2}
CAMERA_ID = {"right": 1, "left": 2}


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def forward(arm, q):
    """The end effector centre in the base frame at joints q (nominal)."""
    rows = dh_rows(arm)
    T = dh(rows[0][3], rows[0][1], rows[0][0], rows[0][2])
    for k in range(6):
        a, d, alpha, off = rows[k + 1]
        T = T @ dh(q[k] + off, d, a, alpha)
    a, d, alpha, off = rows[7]
    return (T @ dh(off, d, a, alpha))[:3, 3]


def sessions(folder, leica_only=False):
    names = sorted(f for f in os.listdir(folder) if f.endswith(".mat"))
    keep = [f for f in names if not (f.startswith("leica_rep_") or f.startswith("updated_"))]
    if leica_only:
        keep = [f for f in keep if f.startswith("leica_")]
    if not keep:
        sys.exit(f"motoman_bench: no session files (*.mat, not rep_* or updated_*) in {folder}")
    return [(f[:-len("_dataset.mat")], scipy.io.loadmat(os.path.join(folder, f))["dataset"]) for f in keep]


def samples_of(arm, data, faces):
    """One row per pose and face seen by both cameras: (pose, face, q, uv_left, uv_right, leica)."""
    rows = data[data[:, COLUMNS["arm"]] == ARM_ID[arm]]
    seen = {}
    for r in rows:
        key = (int(r[COLUMNS["pose"]]), int(r[COLUMNS["face"]]))
        seen.setdefault(key, {})[int(r[COLUMNS["camera"]])] = r
    out = []
    for (pose, face), by in sorted(seen.items()):
        if len(by) != 2 or (faces is not None and face not in faces):
            continue
        r = by[CAMERA_ID["right"]]
        q = r[JOINT_COLUMNS[arm]]
        out.append((pose, face, q, by[CAMERA_ID["left"]][4:6], r[4:6], r[LEICA]))
    return out


def tape_measure(eye, target):
    """Where a camera stands, to 10 cm, and the point it looks at."""
    T = np.eye(4)
    for a, d, alpha, off in EYE_CHAINS[eye]:
        T = T @ dh(off, d, a, alpha)
    position = np.round(T[:3, 3], 1)
    return position, np.round(target, 1)


def fmt(x):
    return repr(float(x))


def point_name(arm, face, joint):
    """A face's name among rig.points: face3, or left_face3 in a joint rig (both arms' faces)."""
    return f"{arm}_face{face}" if joint else f"face{face}"


def arm_links(arm, free_of, first):
    """An arm's links as config lines (indented for a list): TT, S, L, U, R, B, T.

    The first arm's TT and S's offset and s are fixed: with fixed cameras the
    base frame is its base. A second arm's are free: they place it against
    the first (the torso link between them, unknown to the cameras)."""
    rows = dh_rows(arm)
    tt_free = [] if first else ["theta_off", "s", "a", "alpha"]
    s_free = ["a", "alpha"] if first else ["theta_off", "s", "a", "alpha"]
    lines = [
        f"- {{convention: dh, theta_off: {fmt(rows[0][3])}, s: {fmt(rows[0][1])}, a: {fmt(rows[0][0])}, "
        f"alpha: {fmt(rows[0][2])}, free: {free_of(tt_free)}}}  # TT: the torso to the arm (E fixed at 0)",
        f"- {{convention: dh, theta_off: {fmt(rows[1][3])}, s: {fmt(rows[1][1])}, a: {fmt(rows[1][0])}, "
        f"alpha: {fmt(rows[1][2])}, free: {free_of(s_free)}}}  # S",
        # L and U turn about parallel axes (alpha = pi): Hayati, s = 0; the first arm's a sets the unit.
        f"- {{convention: hayati, theta_off: {fmt(rows[2][3])}, a: {fmt(rows[2][0])}, alpha: {fmt(rows[2][2])}, "
        f"free: {free_of(['theta_off', 'alpha', 'beta'] if first else ['theta_off', 'a', 'alpha', 'beta'])}}}  # L",
    ]
    for k, label in ((3, "U"), (4, "R"), (5, "B")):
        a, d, alpha, off = rows[k]
        lines.append(f"- {{convention: dh, theta_off: {fmt(off)}, s: {fmt(d)}, a: {fmt(a)}, alpha: {fmt(alpha)}, "
                     f"free: {free_of(['theta_off', 's', 'a', 'alpha'])}}}  # {label}")
    # T to the end effector's centre (the EE row folded in): the tip, which the
    # Leica grades; the faces are points beside it.
    lines.append(f"- {{convention: dh, s: {fmt(rows[6][1] + rows[7][1])}, free: []}}  # T, to the end effector's centre")
    return lines


def write_config(path, arms, faces, target, samples_csv, camera_only, group_by, name, prior=None, lens="given"):
    """arms: one arm's name (rig.arm) or several (rig.arms, the first the base frame); faces: per arm."""
    joint = len(arms) > 1

    def free_of(free):
        """The free list, and with `prior` (length, angle std) a prior on each."""
        if camera_only or not free:
            return "[]"
        text = "[" + ", ".join(free) + "]"
        if prior:
            sigma = ", ".join(f"{p}: {fmt(prior[0] if p in ('s', 'a') else prior[1])}" for p in free)
            text += f", prior: {{sigma: {{{sigma}}}}}"
        return text
    lines = ["autocal: 1", f"name: {name}", "unit: m", "rig:"]
    if joint:
        lines.append("  arms:")
        for k, arm in enumerate(arms):
            lines.append(f"    {arm}:")
            lines += ["      " + x for x in arm_links(arm, free_of, k == 0)]
    else:
        lines.append("  arm:")
        lines += ["    " + x for x in arm_links(arms[0], free_of, True)]
    lines.append("  points:")
    for arm in arms:
        rows = dh_rows(arm)
        for face in faces[arm]:
            x, y, z = FACES[face - 1]
            lines.append(f"    - {{name: {point_name(arm, face, joint)}, " + (f"arm: {arm}, " if joint else "") +
                         f"theta_off: {fmt(math.atan2(y, x))}, s: {fmt(rows[6][1] + rows[7][1] + z)}, "
                         f"a: {fmt(math.hypot(x, y))}, free: {free_of(['theta_off', 's', 'a'])}}}")
    lines.append("  cameras:")
    for eye in ("left", "right"):
        fx, fy, c_v, c_u = EYES[eye]
        position, look_at = tape_measure(eye, target)
        radial = "" if lens == "none" else "".join(f"k{k + 1}: {fmt(c)}, " for k, c in enumerate(LENSES[eye]))
        free = "f, aspect, u_off, v_off" + (", k1, k2, k3" if lens == "free" else "")
        lines.append(f"    {eye}: {{width: 6000, height: 4000, f: {fmt(fx)}, aspect: {fmt(fy / fx)}, u_off: {fmt(-c_u)}, "
                     f"v_off: {fmt(-c_v)}, {radial}free: [{free}],")
        lines.append(f"            pose: {{position: [{', '.join(fmt(v) for v in position)}], "
                     f"look_at: [{', '.join(fmt(v) for v in look_at)}]}}}}")
    lines += ["data:", f"  samples: {samples_csv}", "solver:", "  residual: image", "validation:"]
    lines += ["  group_by: recording"] if group_by else ["  folds: 5"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_samples(path, rows, joint):
    """rows: (arm, recording, pose, face, q, uv_left, uv_right, leica)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["recording", "pose", "point"] + (["arm"] if joint else []) + [f"joint_{k}" for k in range(1, 7)] +
                   ["u_left", "v_left", "u_right", "v_right"])
        for arm, rec, pose, face, q, uvl, uvr, _ in rows:
            w.writerow([rec, pose, point_name(arm, face, joint)] + ([arm] if joint else []) +
                       [repr(float(v)) for v in q] + [repr(float(v)) for v in (*uvl, *uvr)])


def write_leica_poses(path, poses, point, arm):
    """One row per pose with a Leica point: the readings `predict` needs, and
    the point it predicts (a face, or the tip: the end effector's centre) of
    `arm`."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["point", "arm"] + [f"joint_{k}" for k in range(1, 7)])
        for q in poses:
            w.writerow([point, arm] + [repr(float(v)) for v in q])


def run(cmd, log):
    with open(log, "a") as out:
        out.write("$ " + " ".join(cmd) + "\n")
        out.flush()
        return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT).returncode


def predict(autocal, rig_file, csv_in, csv_out, log):
    if run([autocal, "predict", rig_file, "--samples", csv_in, "--out", csv_out], log) != 0:
        sys.exit(f"motoman_bench: autocal predict failed; see {log}")
    with open(csv_out) as f:
        r = list(csv.DictReader(f))
    return np.array([[float(x["tip_x"]), float(x["tip_y"]), float(x["tip_z"])] for x in r])


def similarity_residuals(p, q):
    """Residuals q - (s R p + t) of the least-squares similarity (Umeyama 1991)."""
    mp, mq = p.mean(0), q.mean(0)
    P, Q = p - mp, q - mq
    U, S, Vt = np.linalg.svd(Q.T @ P / len(p))
    D = np.eye(3)
    D[2, 2] = np.sign(np.linalg.det(U) * np.linalg.det(Vt))
    R = U @ D @ Vt
    s = np.trace(np.diag(S) @ D) / (P ** 2).sum(1).mean()
    return q - (s * (R @ p.T).T + mq - s * R @ mp)


def grade(pred_by_session, leica_by_session):
    """Pooled RMS and mean of the 3-D errors (mm), and each session's RMS."""
    errors, per = [], {}
    for name, p in pred_by_session.items():
        e = np.linalg.norm(similarity_residuals(p, leica_by_session[name]), axis=1) * 1000
        per[name] = math.sqrt((e ** 2).mean())
        errors.append(e)
    e = np.concatenate(errors)
    return math.sqrt((e ** 2).mean()), e.mean(), per


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", help="folder of the Motoman sessions (*.mat)")
    ap.add_argument("--autocal", default=os.path.join(os.path.dirname(__file__), "../../build/app/autocal"))
    ap.add_argument("--out", help="output folder (default: a new temporary one)")
    ap.add_argument("--faces", default="one",
                    help="one: the face each arm shows most often (as the outside run did); all: every face; "
                         "or a list of face numbers (1-20)")
    ap.add_argument("--arms", default="left,right,joint",
                    help="what to calibrate, in turn: left, right (an arm alone) and joint (both arms and the "
                         "shared cameras in one solve, rig.arms)")
    ap.add_argument("--sessions", choices=["all", "leica"], default="all",
                    help="all (but rep_* and updated_*), or only the sessions with Leica points (leica_*)")
    ap.add_argument("--prior", metavar="LENGTH,ANGLE",
                    help="a prior about nominal on every free arm and face parameter: the std of lengths (m) and "
                         "of angles (rad), e.g. 0.001,0.002")
    ap.add_argument("--lens", choices=["given", "free", "none"], default="given",
                    help="the lenses' radial distortion: given (the description's k1 k2 k3, fixed), free (from "
                         "there), or none (a distortion-free pinhole)")
    ap.add_argument("--fit", metavar="REGEX",
                    help="calibrate on the sessions whose name matches (e.g. 6x6x6: the two free-space grids, no "
                         "contact) and grade every session; those left out are predicted, pixels and Leica, by a "
                         "calibration that never saw them")
    ap.add_argument("--grade", choices=["face", "centre"], default="face",
                    help="the point graded against the Leica: the (first) marker face, or the end effector's centre")
    a = ap.parse_args()
    prior = tuple(float(v) for v in a.prior.split(",")) if a.prior else None
    if prior is not None and (len(prior) != 2 or min(prior) <= 0):
        sys.exit("motoman_bench: --prior takes two positive numbers, LENGTH,ANGLE (m, rad), e.g. 0.001,0.002")
    out = a.out or tempfile.mkdtemp(prefix="motoman_bench_")
    os.makedirs(out, exist_ok=True)
    print(f"motoman_bench: writing into {out}")
    data = sessions(a.data, a.sessions == "leica")
    prepared = {arm: prepare(arm, data, a.faces) for arm in ("left", "right")}
    for unit in a.arms.split(","):
        arms = ["left", "right"] if unit == "joint" else [unit]
        if any(arm not in prepared for arm in arms):
            sys.exit(f"motoman_bench: --arms takes left, right and joint, not {unit}")
        bench_unit(a, unit, arms, prepared, out, prior)


def prepare(arm, data, faces_arg):
    """An arm's samples of the faces asked for, its Leica poses per session, and its faces."""
    per_session = [(name, samples_of(arm, d, None)) for name, d in data]
    per_session = [(n, r) for n, r in per_session if r]
    counts = {}
    for _, r in per_session:
        for x in r:
            counts[x[1]] = counts.get(x[1], 0) + 1
    if faces_arg == "all":
        faces = sorted(counts)
    elif faces_arg == "one":
        faces = [max(counts, key=counts.get)]
    else:
        faces = [int(f) for f in faces_arg.split(",")]
    rows, leica = [], {}
    for name, r in per_session:
        label = name[len("leica_"):] if name.startswith("leica_") else name
        for pose, face, q, uvl, uvr, lp in r:
            if face in faces:
                rows.append((arm, label, pose, face, q, uvl, uvr, lp))
        # The Leica point of each pose (one per pose; the rows of a pose share it).
        by_pose = {}
        for pose, face, q, uvl, uvr, lp in r:
            if np.all(np.isfinite(lp)) and np.any(lp != 0):
                by_pose.setdefault(pose, (q, lp))
        if len(by_pose) >= 4:
            leica[name] = (label, [v[0] for v in by_pose.values()], np.array([v[1] for v in by_pose.values()]))
    centres = np.array([forward(arm, r[4]) for r in rows])
    return {"faces": faces, "rows": rows, "leica": leica, "centres": centres}


def bench_unit(a, unit, arms, prepared, out, prior):
    """One calibration unit: an arm alone, or both arms in one solve (unit "joint")."""
    joint = len(arms) > 1
    folder = os.path.join(out, unit)
    os.makedirs(folder, exist_ok=True)
    log = os.path.join(folder, "bench.log")
    open(log, "w").close()
    faces = {arm: prepared[arm]["faces"] for arm in arms}
    every = [r for arm in arms for r in prepared[arm]["rows"]]
    rows = [r for r in every if a.fit is None or re.search(a.fit, r[1])]
    if not rows:
        sys.exit(f"motoman_bench: --fit {a.fit} matches no session of {unit}")
    fitted = sorted({r[1] for r in rows})
    target = np.concatenate([prepared[arm]["centres"] for arm in arms]).mean(0)
    samples_csv = os.path.join(folder, "samples.csv")
    write_samples(samples_csv, rows, joint)
    for arm in arms:
        p = prepared[arm]
        print(f"{unit}: {arm} arm: {len(p['rows'])} samples of face(s) {p['faces']} from "
              f"{len({r[1] for r in p['rows']})} sessions; {sum(len(v[1]) for v in p['leica'].values())} Leica poses in "
              f"{len(p['leica'])} sessions")
        for name, (rec, qs, _) in p["leica"].items():
            write_leica_poses(os.path.join(folder, f"leica_{arm}_{rec}.csv"), qs,
                              point_name(arm, p["faces"][0], joint) if a.grade == "face" else "tip", arm)
    results = {}
    variants = [("calibrated", False, False), ("camera_only", True, False)]
    if len(fitted) >= 3:
        variants.append(("leave_one_out", False, True))
    else:
        print(f"  leave one recording out: not run, {len(fitted)} session(s) in the fit ({', '.join(fitted)})")
    for variant, camera_only, group_by in variants:
        cfg = os.path.join(folder, f"{variant}.yaml")
        write_config(cfg, arms, faces, target, samples_csv, camera_only, group_by, f"motoman_{unit}_{variant}", prior,
                     a.lens)
        code = run([a.autocal, "run", cfg, "--out", os.path.join(folder, variant)], log)
        results[variant] = (cfg, os.path.join(folder, variant, "result.yaml"), code)
        print(f"  autocal run {variant}: exit {code}")
        summary = os.path.join(folder, variant, "summary.md")
        if os.path.exists(summary):
            for line in open(summary):
                if line.startswith(("- **Fit:**", "- **Validation:**", "- **Weak direction:**", "- **Priors:**")):
                    print("    " + line.strip()[2:])
                elif line.startswith("| ") and variant == "leave_one_out" and "recording" not in line and \
                        "---" not in line and line.count("|") == 6:
                    print("    " + line.strip())
    for arm in arms:
        leica = prepared[arm]["leica"]
        table = []
        for label, rig_file in (("nominal", results["calibrated"][0]), ("camera-only", results["camera_only"][1]),
                                ("calibrated", results["calibrated"][1])):
            if not os.path.exists(rig_file):
                table.append((label, None))
                continue
            pred = {n: predict(a.autocal, rig_file, os.path.join(folder, f"leica_{arm}_{rec}.csv"),
                               os.path.join(folder, f"pred_{label}_{arm}_{rec}.csv"), log)
                    for n, (rec, _, _) in leica.items()}
            table.append((label, grade(pred, {n: v[2] for n, v in leica.items()})))
        print(f"  {arm} arm, Leica, one similarity per session (mm): pooled RMS, mean")
        for label, g in table:
            print(f"    {label:12s} " + ("(no result)" if g is None else f"{g[0]:.3f}  {g[1]:.3f}"))
        for label, g in table:
            if g is not None:
                print(f"    {label:12s} per session RMS: " + ", ".join(f"{n} {v:.3f}" for n, v in sorted(g[2].items())))
    unseen = [r for r in every if r[1] not in fitted]
    if unseen and os.path.exists(results["calibrated"][1]):
        held_out_pixels(a, arms, joint, unseen, results["calibrated"][1], folder, log)
    # Leave one session out: calibrate without it (both arms' rows of it, in
    # a joint solve), grade it.
    if len(fitted) < 2:
        return
    print("  held out, one session at a time (calibrated without it):")
    for rec in sorted({v[0] for arm in arms for v in prepared[arm]["leica"].values()} & set(fitted)):
        keep = [r for r in rows if r[1] != rec]
        if {r[0] for r in keep} != set(arms):
            print(f"    {rec}: not held out, the only session in the fit of an arm")
            continue
        sub = os.path.join(folder, f"without_{rec}.csv")
        write_samples(sub, keep, joint)
        cfg = os.path.join(folder, f"without_{rec}.yaml")
        write_config(cfg, arms, faces, target, sub, False, False, f"motoman_{unit}_without_{rec}", prior, a.lens)
        res = os.path.join(folder, f"without_{rec}.result.yaml")
        code = run([a.autocal, "calibrate", cfg, "--out", res], log)
        if code != 0 or not os.path.exists(res):
            print(f"    {rec}: calibration without it failed (exit {code}; {log})")
            continue
        for arm in arms:
            for name, (label, qs, lp) in prepared[arm]["leica"].items():
                if label != rec:
                    continue
                p = predict(a.autocal, res, os.path.join(folder, f"leica_{arm}_{rec}.csv"),
                            os.path.join(folder, f"pred_without_{arm}_{rec}.csv"), log)
                e = np.linalg.norm(similarity_residuals(p, lp), axis=1) * 1000
                print(f"    {name} ({arm} arm): Leica RMS {math.sqrt((e ** 2).mean()):.3f} mm over {len(e)} poses")


def held_out_pixels(a, arms, joint, unseen, rig_file, folder, log):
    """The sessions the fit did not see (--fit), predicted by it: each one's
    image RMS (px) and its mean residual (the part a constant offset would
    explain)."""
    samples = os.path.join(folder, "unseen.csv")
    write_samples(samples, unseen, joint)
    out = os.path.join(folder, "unseen_predicted.csv")
    if run([a.autocal, "predict", rig_file, "--samples", samples, "--out", out], log) != 0:
        sys.exit(f"motoman_bench: autocal predict failed; see {log}")
    with open(out) as f:
        predicted = list(csv.DictReader(f))
    keys = ("u_left", "v_left", "u_right", "v_right")
    by = {}
    for r, p in zip(unseen, predicted):
        e = np.array([float(p[k]) for k in keys]) - np.array([*r[5], *r[6]], dtype=float)
        by.setdefault((r[0], r[1]), []).append(e)
    print("  sessions not in the fit, predicted by it: image RMS (px), and the share of its square a constant "
          "offset explains")
    for (arm, rec), e in sorted(by.items()):
        e = np.array(e)
        square = (e ** 2).sum(1).mean()
        offset = (e.mean(0) ** 2).sum()
        print(f"    {rec} ({arm} arm, {len(e)} samples): {math.sqrt(square / 4):.2f} px, "
              f"offset {100 * offset / square:.0f} %")
    relocalise(a, joint, unseen, rig_file, folder, log)


def camera_centres(rig):
    """Each fixed camera's centre in the base frame, from its OpenCV extrinsics (x_cv = R x_base + t)."""
    out = {}
    for name, c in rig["cameras"].items():
        R = Rotation.from_rotvec(np.array(c["pose"]["rvec"], dtype=float)).as_matrix()
        out[name] = -R.T @ np.array(c["pose"]["tvec"], dtype=float)
    return out


def relocalise(a, joint, unseen, rig_file, folder, log):
    """Each session the fit did not see, with the fit's arm, points and
    intrinsics held and only the two cameras' poses refitted to it: if it
    then fits as the fit's own sessions do, what changed between them is
    where the cameras stood against the robot's base, not the arm."""
    fitted = yaml.safe_load(open(rig_file))
    rig = fitted["rig"]
    chains = [rig["arm"]] if "arm" in rig else list(rig["arms"].values())
    for link in [l for chain in chains for l in chain] + rig.get("points", []):
        link["free"] = []
        link.pop("prior", None)
    for c in rig["cameras"].values():
        c["free"] = []
        c.pop("prior", None)
        c["pose"]["free"] = True
    before = camera_centres(rig)
    print("  the same sessions with only the cameras' poses refitted (the arm held): image RMS (px), and how far "
          "each camera's centre moved (mm)")
    for rec in sorted({r[1] for r in unseen}):
        rows = [r for r in unseen if r[1] == rec]
        if len(rows) < 10:
            print(f"    {rec}: {len(rows)} samples, too few for two camera poses")
            continue
        samples = os.path.join(folder, f"relocalise_{rec}.csv")
        write_samples(samples, rows, joint)
        cfg = {"autocal": 1, "name": f"relocalise_{rec}", "unit": fitted.get("unit", "m"), "rig": rig,
               "data": {"samples": samples}, "solver": {"residual": "image", "initialize": "none"}}
        path = os.path.join(folder, f"relocalise_{rec}.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(cfg, f, sort_keys=False)
        out = os.path.join(folder, f"relocalise_{rec}.result.yaml")
        if run([a.autocal, "calibrate", path, "--out", out], log) != 0 or not os.path.exists(out):
            print(f"    {rec}: the cameras' poses alone did not converge ({log})")
            continue
        result = yaml.safe_load(open(out))
        after = camera_centres(result["rig"])
        moved = ", ".join(f"{name} {1000 * np.linalg.norm(after[name] - before[name]):.1f}" for name in sorted(after))
        print(f"    {rec} ({len(rows)} samples): {result['image_rms']:.2f} px; moved {moved}")


if __name__ == "__main__":
    main()
