"""Scenes of kind ``gravity``: the thesis's ellipse examples without a frame (5.2, Boxes 3-4).

* ``experiment = "incline"`` (5.2.1, Fig. 32): an ellipse dropped from rest onto
  an inclined plane comes to rest with its long axis askew to the plane; a disc
  of the same area, dropped further downhill, rolls away. Stages: the drop
  (``steps``), then ``creep_steps`` more, over which the resting grain's creep
  is measured.
* ``experiment = "heap"`` (5.2.2, Fig. 33): a column of ellipses (``[build]``:
  the packing builder's grains, unwrapped into a rectangle of ``column``
  proportions) settles on a plate between two walls (``wall_steps``); the walls
  go and the heap spreads; stages end at the ``times`` after that (the thesis's
  t = 75, 375, 750), where the slope of each flank is measured.

Grains interact by ``pair_style rve/ellipse`` and touch the plane, plate and
walls through ``fix rve/ellipse/wall`` with the same law; gravity is ``fix
gravity``, the integrator ``fix rve/relax`` with the thesis's global damping
``alpha_g``. Each stage is a row of the result group ``stages``, with its
configuration (:func:`rvelab.load_steps.configuration`) and a restart file, so
``--resume`` continues after the last completed stage.
"""

import math

import numpy as np

from rvelab.engine import gather_by_id
from rvelab.errors import SetupError
from rvelab.lifecycle import Progress, record_resumed_scene, result_attributes, run_lifecycle
from rvelab.signals import check_interrupt
from rvelab.results import ResultFile

GROUP = "stages"


def run_gravity(scene, out, resume=False, progress=print, allow_changes=False):
    """Run a gravity scene into the HDF5 file ``out``; returns ``out``."""
    experiment = EXPERIMENTS[scene["gravity"]["experiment"]](scene)
    say = Progress(progress)
    with run_lifecycle(scene, out, resume, allow_changes=allow_changes) as paths:
        res = ResultFile(paths.out, result_attributes(scene, units="lj", dimension=2,
                                                      experiment=scene["gravity"]["experiment"]), resume=resume)
        if resume:
            record_resumed_scene(res, scene, paths)
        done = res.rows(GROUP) if resume else 0
        lmp = experiment.start(paths.work, paths.work / f"stage-{done - 1}.restart" if done else None)
        stages = experiment.stages()  # after start(): the heap's walls stand where its column was built
        try:
            for k in range(done, len(stages)):
                check_interrupt()
                name, commands, steps = stages[k]
                # a fix a restart file did not keep (the heap's walls) is not there to remove
                experiment.command(lmp, [c for c in commands if not (c.startswith("unfix ")
                                                                     and not lmp.has_id("fix", c.split()[1]))])
                lmp.command(f"run {int(steps)}")
                record, config = experiment.measure(lmp, k)
                lmp.command(f"write_restart {paths.work / f'stage-{k}.restart'}")
                with res.step():
                    for key, value in config.items():
                        res.put(f"{GROUP}/configuration/{k:05d}/{key}", value)
                    res.append(GROUP, record)
                old = paths.work / f"stage-{k - 1}.restart"
                if old.exists():
                    old.unlink()
                say(f"[{scene.name}] stage {k} ({name}) done  t {record['time']:.4g}  " + experiment.line(record))
        finally:
            lmp.close()
    return out


def _law(contact):
    from rvelab.models import ellipse_contact_commands

    return ellipse_contact_commands(contact)[1].split(None, 3)[3]  # what follows "pair_coeff * *"


class _Experiment:
    def __init__(self, scene):
        self.scene, self.g = scene, scene["gravity"]
        if scene["contact"]["model"] != "ellipse":
            raise SetupError(f"scene {scene.path}: a gravity scene needs [contact] model = \"ellipse\"")
        self.law = _law(scene["contact"])

    def command(self, lmp, lines):
        from rvelab.engine import commands

        commands(lmp, lines, f"scene {self.scene.name}")

    def start(self, work, restart):
        """The LAMMPS instance: new (data file written into ``work``) or from a stage's restart file."""
        from rvelab.engine import lammps_instance
        from rvelab.particle_kinds import after_restart_commands

        lmp = lammps_instance()
        if restart is not None:
            self.command(lmp, [f"read_restart {restart}"] + after_restart_commands("ellipse") + self.common()
                         + self.restart_fixes())
            return lmp
        self.command(lmp, self.setup(work))
        return lmp

    def common(self):
        g = self.g
        return ["comm_modify vel yes", "neighbor 1.0 bin", "neigh_modify every 1 delay 0 check yes",
                f"timestep {float(self.scene['scene']['timestep'])!r}",
                f"fix rvelab_gravity all gravity {float(g['g'])!r} vector 0 -1 0",
                f"fix rvelab_relax all rve/relax alpha {float(g['alpha_g'])!r}", "fix rvelab_2d all enforce2d",
                "compute rvelab_pairs all rve/ellipse/contacts"]

    def wall(self, name, point, normal):
        return f"fix {name} all rve/ellipse/wall {self.law} plane {point[0]!r} {point[1]!r} {normal[0]!r} {normal[1]!r}"


class Incline(_Experiment):
    """5.2.1: an ellipse and a disc of its area on a plane at ``slope`` degrees."""

    def __init__(self, scene):
        super().__init__(scene)
        a, b = (float(v) for v in self.g["semi_axes"])
        if not (b > 0 and a >= b):
            raise SetupError(f"scene {scene.path}: [gravity] semi_axes must be [a, b] with a >= b > 0 (an aspect "
                             f"ratio a/b >= 1), got {self.g['semi_axes']}")
        self.a, self.b = a, b
        s = math.radians(float(self.g["slope"]))
        self.normal = (-math.sin(s), math.cos(s))
        self.along = np.array([math.cos(s), math.sin(s)])  # uphill

    def _drop_point(self, a, b, theta, downhill):
        c, sn = math.cos(theta), math.sin(theta)
        n = self.normal
        h = math.sqrt(n[0] ** 2 * (a * a * c * c + b * b * sn * sn) + 2 * n[0] * n[1] * (a * a - b * b) * c * sn
                      + n[1] ** 2 * (a * a * sn * sn + b * b * c * c))
        p = np.array(n) * (h + 0.05 * b) - downhill * self.along
        return [float(v) for v in p]

    def setup(self, work):
        a, b, g = self.a, self.b, self.g
        theta = math.radians(float(g["slope"]) + float(g["tilt"]))
        r = math.sqrt(a * b)
        self.x0 = [self._drop_point(a, b, theta, 0.0), self._drop_point(r, r, 0.0, 20.0 * a)]
        steps = g["steps"] + g["creep_steps"]
        reach = 2.0 * steps * float(self.scene["scene"]["timestep"]) * math.sqrt(float(g["g"]) * a) + 40 * a
        rho = float(self.scene["build"]["density"]) if self.scene.has("build") else 1.0
        lines = ["units lj", "dimension 2", "atom_style bpm/sphere", "boundary f f p",
                 f"region box block {-reach!r} {reach!r} {-reach!r} {reach!r} -0.5 0.5", "create_box 1 box",
                 "fix rvelab_ellipse all property/atom d2_ellipse 2 d_theta ghost yes"]
        for (x, y), (sa, sb, th) in zip(self.x0, ((a, b, theta), (r, r, 0.0))):
            lines += [f"create_atoms 1 single {x!r} {y!r} 0"]
        for tag, (sa, sb, th) in enumerate(((a, b, theta), (r, r, 0.0)), start=1):
            lines += [f"set atom {tag} diameter {2 * sa!r} d2_ellipse[1] {sa!r} d2_ellipse[2] {sb!r} "
                      f"quat 0 0 1 {math.degrees(th)!r} mass {rho * math.pi * sa * sb!r}"]
        lines += [f"pair_style rve/ellipse", f"pair_coeff * * {self.law}"]
        return lines + self.common() + self.restart_fixes()

    def restart_fixes(self):
        return [self.wall("rvelab_plane", (0.0, 0.0), self.normal)]

    def stages(self):
        return [("drop", [], self.g["steps"]), ("at rest", [], self.g["creep_steps"])]

    def measure(self, lmp, k):
        from rvelab.load_steps import configuration

        config = configuration(lmp, "ellipse")
        x, theta = config["x"][:, :2], config["theta"]
        v = gather_by_id(lmp, "v", 3)[:, :2]
        angle = (np.degrees(theta[0]) - float(self.g["slope"]) + 90.0) % 180.0 - 90.0
        record = {"time": lmp.extract_global("ntimestep") * float(self.scene["scene"]["timestep"]),
                  "x": x, "theta": theta, "speed": np.linalg.norm(v, axis=1),
                  "travel": (x - np.array(self.x0)) @ self.along, "angle_to_plane": angle,
                  "wall_contacts": lmp.extract_fix("rvelab_plane", 0, 1, 0)}
        # creep: the resting ellipse's way along the plane in the last stage, per 1e4 steps, over b
        record["creep_per_1e4_steps"] = float("nan")
        if k == 1:
            moved = abs(float((x[0] - self._last_x) @ self.along))
            record["creep_per_1e4_steps"] = moved / self.b * 1e4 / self.g["creep_steps"]
        self._last_x = x[0].copy()
        return record, config

    def start(self, work, restart):
        lmp = super().start(work, restart)
        if restart is not None:  # the drop points and the position after the drop, for travel and creep
            self.x0 = [self._drop_point(self.a, self.b, math.radians(float(self.g["slope"]) + float(self.g["tilt"])), 0.0),
                       self._drop_point(math.sqrt(self.a * self.b), math.sqrt(self.a * self.b), 0.0, 20.0 * self.a)]
            self._last_x = gather_by_id(lmp, "x", 3)[0, :2]
        return lmp

    @staticmethod
    def line(record):
        return (f"ellipse: angle to the plane {record['angle_to_plane']:.2f} deg, speed {record['speed'][0]:.3g}; "
                f"disc: travel {record['travel'][1]:.4g}, speed {record['speed'][1]:.3g}")


class Heap(_Experiment):
    """5.2.2: a column of ellipses between walls on a plate; the walls go, the heap spreads."""

    def setup(self, work):
        from rvelab.builders.ellipses import ellipse_packing
        from rvelab.builders.rve import RVE
        from rvelab.builders.write import write_data
        from rvelab.particle_kinds import read_data_commands

        b, g = self.scene["build"], self.g
        col = [float(v) for v in g["column"]]
        packing = ellipse_packing(b["particles"], tuple(b["radii"]), tuple(b["aspect_ratio"]), b["packing_fraction"],
                                  seed=self.scene["scene"]["seed"], aspect=col)
        x = packing.positions.copy()
        x[:, :2] = np.mod(x[:, :2] - packing.lo[:2], np.diag(packing.cell)[:2])  # one rectangle, not periodic
        from rvelab.ellipse_geometry import support

        ab, th = packing.semi_axes, packing.orientations
        hx = support(ab, th, np.tile([1.0, 0.0], (len(ab), 1)))
        hy = support(ab, th, np.tile([0.0, 1.0], (len(ab), 1)))
        self.left, self.right = float((x[:, 0] - hx).min()), float((x[:, 0] + hx).max())
        self.floor = float((x[:, 1] - hy).min())
        top = float((x[:, 1] + hy).max())
        width = self.right - self.left
        rve = RVE(positions=x, dimension=2, frame=None, radii=packing.radii, density=float(b["density"]),
                  semi_axes=ab, orientations=th)
        data = work / "heap.data"
        write_data(rve, data, box=((self.left - 4 * width, self.right + 4 * width),
                                   (self.floor - 2 * ab.max(), top + 2 * width)))
        head, read = read_data_commands("ellipse", data)
        return (["units lj", "dimension 2"] + head + ["boundary f f p"] + read +
                ["pair_style rve/ellipse", f"pair_coeff * * {self.law}"] + self.common() + self.restart_fixes())

    def restart_fixes(self):
        return [self.wall("rvelab_plate", (0.0, getattr(self, "floor", 0.0)), (0.0, 1.0))]

    def stages(self):
        g, dt = self.g, float(self.scene["scene"]["timestep"])
        walls = [self.wall("rvelab_left", (self.left, 0.0), (1.0, 0.0)),
                 self.wall("rvelab_right", (self.right, 0.0), (-1.0, 0.0))]
        out = [("settle between the walls", walls, g["wall_steps"])]
        t_prev = 0.0
        for k, t in enumerate(g["times"]):
            steps = int(round((float(t) - t_prev) / dt))
            out.append((f"t = {float(t):g} after the walls went",
                        ["unfix rvelab_left", "unfix rvelab_right"] if k == 0 else [], steps))
            t_prev = float(t)
        return out

    def start(self, work, restart):
        if restart is not None:
            import json

            saved = json.loads((work / "heap.json").read_text())
            self.left, self.right, self.floor = saved["left"], saved["right"], saved["floor"]
            return super().start(work, restart)
        lmp = super().start(work, None)
        import json

        (work / "heap.json").write_text(json.dumps({"left": self.left, "right": self.right, "floor": self.floor}))
        return lmp

    def measure(self, lmp, k):
        from rvelab.load_steps import configuration

        config = configuration(lmp, "ellipse")
        left, right, height = heap_slopes(config["x"], config["shape"], config["theta"], self.floor)
        ke = lmp.get_thermo("ke")
        record = {"time": lmp.extract_global("ntimestep") * float(self.scene["scene"]["timestep"]),
                  "slope_left": left, "slope_right": right, "height": height,
                  "kinetic_energy": ke, "contacts": float(len(config["contacts"]))}
        return record, config

    @staticmethod
    def line(record):
        return (f"slopes {record['slope_left']:.1f} and {record['slope_right']:.1f} deg, height "
                f"{record['height']:.4g}, E_kin {record['kinetic_energy']:.3g}")


def heap_slopes(x, shape, theta, floor, bins=24):
    """Slope angles (degrees) of the left and right flanks of a heap and its height above the floor.

    The free surface is the top of the highest grain in each of ``bins`` columns
    across the heap; each flank is fitted by a line through its columns between
    20 % and 80 % of the height (the crest and the toe left out).
    """
    from rvelab.ellipse_geometry import support

    x = np.asarray(x, float)
    top = x[:, 1] + support(shape, theta, np.tile([0.0, 1.0], (len(x), 1))) - floor
    edges = np.linspace(x[:, 0].min(), x[:, 0].max(), bins + 1)
    col = np.clip(np.digitize(x[:, 0], edges) - 1, 0, bins - 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    surface = np.array([top[col == c].max() if np.any(col == c) else np.nan for c in range(bins)])
    height = float(np.nanmax(surface))
    crest = int(np.nanargmax(surface))
    angles = []
    for part in (slice(0, crest + 1), slice(crest, bins)):
        xs, ys = centres[part], surface[part]
        keep = np.isfinite(ys) & (ys > 0.2 * height) & (ys < 0.8 * height)
        if np.count_nonzero(keep) < 2:
            angles.append(float("nan"))
            continue
        slope = np.polyfit(xs[keep], ys[keep], 1)[0]
        angles.append(float(np.degrees(np.arctan(abs(slope)))))
    return angles[0], angles[1], height


EXPERIMENTS = {"incline": Incline, "heap": Heap}
