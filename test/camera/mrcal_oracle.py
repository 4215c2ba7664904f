#!/usr/bin/python3
"""Oracle test: palace's CAHVOR projection agrees with mrcal's LENSMODEL_CAHVOR.

mrcal (Debian python3-mrcal) writes random CAHVOR models as .cahvor files; palace_cmod reads
them and projects random points; the pixels must agree to 1e-6 px. Unprojected rays must
project back (through mrcal) to within 1e-9 rad of their pixel. This checks palace's parser against mrcal's writer as well as the projection.

usage: mrcal_oracle.py PALACE_CMOD WORKDIR
"""
import os
import subprocess
import sys

import numpy as np
import mrcal
import mrcal.cahvor

TOL_PX = 1e-6
TOL_RAD = 1e-9


def run_cmod(cmod, args, lines):
    out = subprocess.run([cmod] + args, input="\n".join(lines) + "\n", capture_output=True,
                         text=True, check=True)
    return np.array([[float(x) for x in l.split()] for l in out.stdout.strip().splitlines()])


def main():
    cmod, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    rng = np.random.default_rng(20261213)
    worst_px, worst_rad, n_points = 0.0, 0.0, 0
    for trial in range(6):
        W, H = 640 + 160 * trial, 480 + 120 * trial
        f = rng.uniform(300, 1500)
        intrinsics = np.array([
            f, f * rng.uniform(0.98, 1.02),           # fx, fy
            W / 2 + rng.uniform(-20, 20), H / 2 + rng.uniform(-20, 20),  # cx, cy
            rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01),          # alpha, beta
            rng.uniform(-0.01, 0.01), rng.uniform(-0.3, 0.1), rng.uniform(-0.05, 0.1)])
        rt_cam_from_ref = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-2, 2, 3)])
        model = mrcal.cameramodel(intrinsics=('LENSMODEL_CAHVOR', intrinsics),
                                  imagersize=(W, H), extrinsics_rt_fromref=rt_cam_from_ref)
        path = os.path.join(workdir, f"oracle_{trial}.cahvor")
        mrcal.cahvor.write(path, model)

        # Points in front of the camera, spread over (and a little beyond) the image.
        q_seed = np.column_stack([rng.uniform(-0.1 * W, 1.1 * W, 600),
                                  rng.uniform(-0.1 * H, 1.1 * H, 600)])
        v_cam = mrcal.unproject(q_seed, 'LENSMODEL_CAHVOR', intrinsics, normalize=True)
        p_cam = v_cam * rng.uniform(0.5, 100.0, (len(v_cam), 1))
        rt_ref_from_cam = mrcal.invert_rt(rt_cam_from_ref)
        p_ref = mrcal.transform_point_rt(rt_ref_from_cam, p_cam)
        q_mrcal = mrcal.project(p_cam, 'LENSMODEL_CAHVOR', intrinsics)

        q_palace = run_cmod(cmod, ["project", path], [" ".join(f"{x:.17g}" for x in p) for p in p_ref])
        err = np.linalg.norm(q_palace - q_mrcal, axis=1)
        worst_px = max(worst_px, err.max())
        n_points += len(err)

        # Unprojection: palace's ray through each pixel must project back onto that pixel
        # under mrcal. (Comparing with mrcal's own unproject would test mrcal: it iterates and
        # is only ~1e-6 rad exact near the image corners.)
        q_in = q_mrcal[(q_mrcal[:, 0] > 0) & (q_mrcal[:, 0] < W - 1) &
                       (q_mrcal[:, 1] > 0) & (q_mrcal[:, 1] < H - 1)]
        v_palace = run_cmod(cmod, ["unproject", path], [f"{u:.17g} {v:.17g}" for u, v in q_in])
        v_palace_cam = mrcal.rotate_point_r(rt_cam_from_ref[:3], v_palace)
        q_back = mrcal.project(v_palace_cam, 'LENSMODEL_CAHVOR', intrinsics)
        # A pixel error e at focal length f is an angle e / f.
        ang = np.linalg.norm(q_back - q_in, axis=1) / intrinsics[0]
        worst_rad = max(worst_rad, ang.max())

        # The YAML form must give the very same pixels.
        yaml_path = os.path.join(workdir, f"oracle_{trial}.yaml")
        subprocess.run([cmod, "convert", path, yaml_path], check=True)
        q_yaml = run_cmod(cmod, ["project", yaml_path], [" ".join(f"{x:.17g}" for x in p) for p in p_ref[:50]])
        worst_px = max(worst_px, np.abs(q_yaml - q_palace[:50]).max())

    print(f"mrcal oracle: {n_points} points over 6 random CAHVOR models: "
          f"worst projection difference {worst_px:.3g} px (limit {TOL_PX}), "
          f"worst ray angle {worst_rad:.3g} rad (limit {TOL_RAD})")
    if worst_px > TOL_PX or worst_rad > TOL_RAD:
        print("FAILED: palace disagrees with mrcal")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
