#!/usr/bin/python3
"""3-D pictures of the canopy snapshots of a parabench run file (layout: docs/run-file.md).

    studies/render_snapshots.py RUN.h5 --times 0,1,2,5 --out shapes.png
        [--columns 4] [--mirror-y] [--payload-fixed] [--elev 20] [--azim -60] [--title TEXT]

For each requested time the nearest stored snapshot is drawn: membranes as shaded polygons,
cables as lines, the payload (probe "payload", if any) as a dot. --mirror-y also draws the
mirror image about y = 0 (half models with symmetry); --payload-fixed draws every snapshot
relative to the payload position, as the paper's ring-slot sequences are. All panels share one
scale so that sizes compare. Uses Debian's python3-numpy, python3-matplotlib and python3-h5py.
"""
import argparse
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit("render_snapshots.py: error: %s (apt-get install python3-numpy python3-h5py python3-matplotlib)" % e)


def fail(message):
    print("render_snapshots.py: error: " + message, file=sys.stderr)
    sys.exit(1)


class Run:
    """The mesh, the snapshots and the payload probe of a run file."""

    def __init__(self, path):
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            fail("cannot open %s: %s" % (path, e))
        with f:
            for name in ("/mesh/tri", "/mesh/quad", "/mesh/cable", "/snapshots/t", "/snapshots/x"):
                if name not in f:
                    fail("%s has no dataset %s" % (path, name))
            self.tri = np.asarray(f["/mesh/tri"][...], dtype=int)
            self.quad = np.asarray(f["/mesh/quad"][...], dtype=int)
            self.cable = np.asarray(f["/mesh/cable"][...], dtype=int)
            self.t = np.asarray(f["/snapshots/t"][...])
            self.x = np.asarray(f["/snapshots/x"][...])
            self.payload = int(f["/probes/payload"].attrs["node"]) if "/probes/payload" in f else None
        if len(self.t) == 0:
            fail("%s holds no snapshots" % path)

    def nearest(self, time):
        return int(np.argmin(np.abs(self.t - time)))


def draw(ax, run, k, mirror_y, payload_fixed, extent, elev, azim, label):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    x = run.x[k].copy()
    if payload_fixed and run.payload is not None:
        x -= x[run.payload]
    copies = [x]
    if mirror_y:
        m = x.copy()
        m[:, 1] *= -1
        copies.append(m)
    light = np.array([0.3, -0.4, 0.85]) / np.linalg.norm([0.3, -0.4, 0.85])
    for c in copies:
        faces = [c[e] for e in run.tri] + [c[e] for e in run.quad]
        if faces:
            shade = []
            for p in faces:
                n = np.cross(p[1] - p[0], p[2] - p[0])
                norm = np.linalg.norm(n)
                shade.append(0.35 + 0.6 * abs(np.dot(n / norm, light)) if norm > 0 else 0.5)
            colors = [(0.85 * s, 0.45 * s + 0.1, 0.2 * s + 0.05, 1.0) for s in shade]
            ax.add_collection3d(Poly3DCollection(faces, facecolors=colors, edgecolors=(0, 0, 0, 0.15),
                                                 linewidths=0.2))
        if len(run.cable):
            ax.add_collection3d(Line3DCollection([c[e] for e in run.cable], colors="0.2", linewidths=0.5))
        if run.payload is not None:
            p = c[run.payload]
            ax.scatter([p[0]], [p[1]], [p[2]], color="k", s=12)
    centre, half = extent
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(label, fontsize=9)
    ax.tick_params(labelsize=6)


def render(path, times, out, columns=4, mirror_y=False, payload_fixed=False, elev=20.0, azim=-60.0, title=None,
           follow=True):
    """Draws the snapshots nearest to `times` into `out` (PNG). With follow, each panel is
    centred on its own geometry (the system falls and flies); all panels share one size."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Run(path)
    ks = [run.nearest(t) for t in times]
    boxes = []
    for k in ks:
        x = run.x[k] - (run.x[k][run.payload] if payload_fixed and run.payload is not None else 0)
        if mirror_y:
            x = np.vstack([x, x * np.array([1, -1, 1])])
        boxes.append((x.min(axis=0), x.max(axis=0)))
    half = 0.5 * max(float(np.max(hi - lo)) for lo, hi in boxes) * 1.05
    if not follow:
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        half = 0.5 * float(np.max(hi - lo)) * 1.05
    rows = (len(ks) + columns - 1) // columns
    fig = plt.figure(figsize=(3.2 * min(columns, len(ks)), 3.2 * rows))
    for i, k in enumerate(ks):
        ax = fig.add_subplot(rows, min(columns, len(ks)), i + 1, projection="3d")
        lo, hi = boxes[i]
        centre = 0.5 * (lo + hi) if follow else 0.5 * (np.min([b[0] for b in boxes], axis=0) +
                                                         np.max([b[1] for b in boxes], axis=0))
        draw(ax, run, k, mirror_y, payload_fixed, (centre, half), elev, azim, "t = %.3g s" % run.t[k])
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return [float(run.t[k]) for k in ks]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--times", required=True, help="comma-separated times (s); the nearest snapshots are drawn")
    ap.add_argument("--out", required=True, help="PNG file")
    ap.add_argument("--columns", type=int, default=4)
    ap.add_argument("--mirror-y", action="store_true")
    ap.add_argument("--payload-fixed", action="store_true")
    ap.add_argument("--elev", type=float, default=20.0)
    ap.add_argument("--azim", type=float, default=-60.0)
    ap.add_argument("--title")
    a = ap.parse_args()
    try:
        times = [float(t) for t in a.times.split(",")]
    except ValueError:
        fail("--times: expected comma-separated numbers, got '%s'" % a.times)
    if a.columns < 1:
        fail("--columns: expected >= 1")
    drawn = render(a.run, times, a.out, a.columns, a.mirror_y, a.payload_fixed, a.elev, a.azim, a.title)
    print("%s: snapshots at t = %s" % (a.out, ", ".join("%.4g" % t for t in drawn)))


if __name__ == "__main__":
    main()
