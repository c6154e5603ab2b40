"""Configuration: loading, validation against the shipped JSON schema, defaults, digests.

One schema (``railsqueal/schemas/config.schema.json``) holds the structure, the ranges and the
defaults. :func:`load` reads one or more YAML files (later files deep-merged over earlier ones,
as Snakemake does with ``--configfile``), fills the defaults and validates; every error is
reported at once, each naming the key, the value found and what is expected. The Snakefile calls
:func:`validate` on its merged ``config`` dict, so the pipeline and the command line share one
code path (DESIGN.md §3).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Iterable, Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

SCHEMA_RESOURCE = "schemas/config.schema.json"

#: Config sections (or single ``section.key`` entries) that determine each stage's artifact
#: (for the config digest). A simulation-specific stage also depends on that simulation's entry.
STAGE_SECTIONS: dict[str, tuple[str, ...]] = {
    "geometry": ("geometry",),
    "wheelset-modes": (
        "wheelset",
        "geometry.nominal_rolling_radius_m",
        "geometry.flange_back_distance_m",
        "materials",
        "discretisation.f_max_hz",
    ),
    "rail-modes": ("track", "materials", "discretisation.f_max_hz"),
    # the elastic contact is solved at the vehicle's static wheel load (masses: vehicle section)
    "curving-table": ("geometry", "curving", "materials", "vehicle"),
    "curving": ("geometry", "materials", "curving", "vehicle"),
    # the time-domain simulation reads the three artifacts and checks their digests, so its
    # subset holds every section that determines them
    "simulate": ("discretisation", "contact", "dynamics", "materials", "geometry", "vehicle",
                 "wheelset", "track", "curving"),
    # the stability analysis reads the same three artifacts as the simulation (digests checked)
    "stability": ("discretisation", "contact", "dynamics", "stability", "materials",
                  "geometry", "vehicle", "wheelset", "track", "curving"),
    "stability-table": ("run", "stability"),
    "squeal-map": ("squeal_map", "simulations", "stability"),
    # the tables check that every curving state was made with this configuration (digest),
    # so their subset holds the curving stage's sections and the simulations
    "tables": ("run", "simulations", "geometry", "materials", "curving", "vehicle"),
    # post-processing (issue 12): they read the simulate/spectrum/wheelset-modes artifacts and
    # check their schema and simulation id (not their digests: the analysis options alone
    # determine what they compute from them; Snakemake reruns them when an input changes)
    "spectrum": ("analysis",),
    "simulation-figures": ("analysis",),
    "squeal-tables": ("run", "analysis"),
    "squeal-figures": ("run", "analysis"),
    "warmup": (),
    # one wheel's patch of a simulation's curving state (whose digest it checks) with the
    # configured elastic constants, contact grid and time step
    "contact-figures": ("geometry", "materials", "curving", "vehicle", "contact",
                        "discretisation.time_step_s"),
}


class ConfigError(ValueError):
    """Invalid configuration; ``errors`` lists one message per problem."""

    def __init__(self, errors: list[str], source: str = "configuration"):
        self.errors = list(errors)
        self.source = source
        lines = "\n".join(f"  - {e}" for e in self.errors)
        super().__init__(f"{source} is invalid ({len(self.errors)} error(s)):\n{lines}")


@lru_cache(maxsize=1)
def _schema_text() -> str:
    return resources.files("railsqueal").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")


def schema() -> dict:
    """The configuration JSON schema (a fresh copy)."""
    return json.loads(_schema_text())


# --------------------------------------------------------------------------- merging / defaults


def deep_merge(base: Mapping, overlay: Mapping) -> dict:
    """``overlay`` merged over a copy of ``base`` exactly as Snakemake merges configurations.

    A port of ``snakemake.utils.update_config`` (what Snakemake applies to each ``--configfile``
    in turn and to ``--config``; tests/test_config.py compares the two): a mapping of
    ``overlay`` is merged key by key into the value of ``base``, and replaces it when that
    value is not a mapping; lists and scalars replace. An *empty* mapping replaces nothing
    (``key: {}`` over a scalar keeps the scalar), as in Snakemake.
    """
    return _update_config(copy.deepcopy(dict(base)), overlay)


def _update_config(config: Any, overlay: Mapping) -> Any:
    for key, value in overlay.items():
        if not isinstance(config, Mapping):
            config = {}  # a mapping over a non-mapping replaces it (only when it has keys)
        if isinstance(value, Mapping):
            config[key] = _update_config(config.get(key, {}), value)
        else:
            config[key] = copy.deepcopy(value)
    return config


def _resolve(node: dict, root: dict) -> dict:
    ref = node.get("$ref")
    if ref is None:
        return node
    if not ref.startswith("#/"):
        raise ValueError(f"unsupported $ref {ref!r} in the config schema")
    target: Any = root
    for part in ref[2:].split("/"):
        target = target[part]
    merged = dict(target)
    merged.update({k: v for k, v in node.items() if k != "$ref"})
    return merged


def _fill_defaults(instance: Any, node: dict, root: dict) -> None:
    node = _resolve(node, root)
    if isinstance(instance, dict) and "properties" in node:
        for key, sub in node["properties"].items():
            sub_resolved = _resolve(sub, root)
            if key not in instance:
                if "default" in sub_resolved:
                    instance[key] = copy.deepcopy(sub_resolved["default"])
                elif sub_resolved.get("type") == "object" and "properties" in sub_resolved:
                    instance[key] = {}
                else:
                    continue
            _fill_defaults(instance[key], sub_resolved, root)
    elif isinstance(instance, list) and isinstance(node.get("items"), dict):
        for item in instance:
            _fill_defaults(item, node["items"], root)


def section_defaults(section: str) -> dict:
    """The schema's defaults of one top-level section (the only place defaults are written)."""
    root = schema()
    if section not in root["properties"]:
        raise ValueError(
            f"section: value {section!r}; expected one of {', '.join(root['properties'])}"
        )
    out: dict = {}
    _fill_defaults(out, _resolve(root["properties"][section], root), root)
    return out


def with_defaults(cfg: Mapping) -> dict:
    """A copy of ``cfg`` with every schema default filled in where the key is absent."""
    out = copy.deepcopy(dict(cfg))
    root = schema()
    _fill_defaults(out, root, root)
    return out


# --------------------------------------------------------------------------- validation


def _key_path(parts: Iterable[Any]) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _describe_expected(error) -> str:
    validator = error.validator
    value = error.validator_value
    if validator == "type":
        kinds = value if isinstance(value, list) else [value]
        return "a " + " or ".join(kinds)
    if validator == "minimum":
        return f"a number >= {value}"
    if validator == "exclusiveMinimum":
        return f"a number > {value}"
    if validator == "maximum":
        return f"a number <= {value}"
    if validator == "exclusiveMaximum":
        return f"a number < {value}"
    if validator == "enum":
        return "one of " + ", ".join(repr(v) for v in value)
    if validator == "pattern":
        return f"a string matching {value!r}"
    if validator == "required":
        return "the key to be present"
    if validator == "minItems":
        return f"at least {value} item(s)"
    if validator == "uniqueItems":
        return "no repeated items"
    return f"{validator} {value!r}"


def _format_error(error) -> str:
    path = list(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        return "; ".join(
            f"{_key_path([*path, key])}: unknown key (value {error.instance[key]!r}); "
            f"expected one of: {', '.join(allowed)}"
            for key in extra
        )
    if error.validator == "required":
        missing = error.message.split("'")[1] if "'" in error.message else "?"
        return f"{_key_path([*path, missing])}: missing; expected the key"
    hint = ""
    if error.validator == "type" and isinstance(error.instance, str):
        try:
            float(error.instance)
            hint = " (a number written as a string: YAML 1.1 reads 5e-6 as text, write 5.0e-6)"
        except ValueError:
            hint = " (units belong in the key name, values are plain numbers)"
    return (
        f"{_key_path(path)}: value {error.instance!r}; expected {_describe_expected(error)}{hint}"
    )


def _num(value: Any) -> str:
    """A value in a message as written in the configuration (no ``np.float64(...)`` reprs)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(
            value, "__float__"):
        return repr(value)
    return str(value) if isinstance(value, int) else repr(float(value))


def _is_num(*values: Any) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _section(cfg: Mapping, name: str) -> Mapping:
    value = cfg.get(name)
    return value if isinstance(value, Mapping) else {}


def _ordered(errors: list[str], sec: Mapping, section: str, lo: str, hi: str) -> None:
    """``section.lo`` must be below ``section.hi``."""
    a, b = sec.get(lo), sec.get(hi)
    if _is_num(a, b) and a >= b:
        errors.append(f"{section}.{lo}: value {_num(a)}; expected less than {section}.{hi} "
                      f"({_num(b)})")


def _range_errors(cfg: Mapping) -> list[str]:
    """Ranges that depend on other keys: frequency and time windows, the table ranges."""
    errors: list[str] = []
    track, curving = _section(cfg, "track"), _section(cfg, "curving")
    _ordered(errors, track, "track", "receptance_f_min_hz", "receptance_f_max_hz")
    for what, unit in (("lateral_shift", "m"), ("yaw", "mrad")):
        lo, hi = f"table_{what}_min_{unit}", f"table_{what}_max_{unit}"
        step = f"table_{what}_step_{unit}"
        a, b, st = curving.get(lo), curving.get(hi), curving.get(step)
        if _is_num(a, b, st) and b - a < st:
            errors.append(f"curving.{hi}: value {_num(b)}; expected at least one step "
                          f"(curving.{step} = {_num(st)}) above curving.{lo} ({_num(a)})")
    analysis = _section(cfg, "analysis")
    _ordered(errors, analysis, "analysis", "min_frequency_hz", "max_frequency_hz")
    disc = _section(cfg, "discretisation")
    dt, duration = disc.get("time_step_s"), disc.get("duration_s")
    if _is_num(dt, duration) and duration < dt:
        errors.append(f"discretisation.duration_s: value {_num(duration)}; expected at least "
                      f"one time step (discretisation.time_step_s = {_num(dt)})")
    transient = analysis.get("transient_s")
    if _is_num(transient, duration) and transient >= duration:
        errors.append(f"analysis.transient_s: value {_num(transient)}; expected less than "
                      f"discretisation.duration_s ({_num(duration)}): the spectra need a record "
                      "after the transient")
    return errors


#: |h / s| the curving model admits (solver.cant_angle: sin θ = h/s < 1/2, θ < 30°)
MAX_CANT_RATIO = 0.5
#: m/s², as in railsqueal.curving.solver
_G_ACC = 9.81


def _cant_errors(cfg: Mapping) -> list[str]:
    """Zero cant deficiency (V²/R = g h/s) must give a cant the curving model can take."""
    errors: list[str] = []
    if not isinstance(cfg.get("curving"), Mapping):
        return errors  # a stage subset without the curving section: not its concern
    s = cfg["curving"].get("rail_distance_m", section_defaults("curving")["rail_distance_m"])
    entries: list[tuple[str, Any]] = []
    if isinstance(cfg.get("simulations"), list):
        entries = [(f"simulations[{i}]", e) for i, e in enumerate(cfg["simulations"])]
    elif isinstance(cfg.get("simulation"), Mapping):
        entries = [("simulation", cfg["simulation"])]
    for where, entry in entries:
        if not isinstance(entry, Mapping):
            continue
        radius, speed = entry.get("radius_m"), entry.get("speed_kmh")
        if not (_is_num(radius, speed, s) and radius > 0 and s > 0):
            continue
        v = speed / 3.6
        h = s * v * v / (_G_ACC * radius)
        if h / s >= MAX_CANT_RATIO:
            v_max = math.sqrt(MAX_CANT_RATIO * _G_ACC * radius) * 3.6
            errors.append(
                f"{where}.speed_kmh: value {_num(speed)}; simulation {entry.get('id')!r} on "
                f"radius_m {_num(radius)} needs a cant h = {h:.3f} m for zero cant deficiency "
                f"(V²/R = g h/s, s = curving.rail_distance_m = {_num(s)} m); expected "
                f"h < {MAX_CANT_RATIO * s:.3f} m (s/2, a cant angle below 30°), i.e. "
                f"speed_kmh < {v_max:.1f} at this radius")
    return errors


#: keys of WheelsetGeometry that come from the geometry section (pipeline.wheelset_section)
_WHEELSET_FROM_GEOMETRY = {
    "nominal_radius_m": "geometry.nominal_rolling_radius_m",
    "taping_line_half_distance_m": "geometry.flange_back_distance_m",
}


def _wheelset_errors(cfg: Mapping) -> list[str]:
    """The wheelset section's dimensions must make a wheelset (WheelsetGeometry.problems)."""
    wheelset = cfg.get("wheelset")
    if not isinstance(wheelset, Mapping):
        return []
    from railsqueal.wheelset.geometry import WheelsetGeometry

    geometry = {**section_defaults("geometry"), **_section(cfg, "geometry")}
    values = {**section_defaults("wheelset"), **wheelset}
    names = set(WheelsetGeometry.__dataclass_fields__)
    kwargs = {k: v for k, v in values.items() if k in names}
    r0, fb = geometry.get("nominal_rolling_radius_m"), geometry.get("flange_back_distance_m")
    if not (_is_num(r0, fb) and all(
            _is_num(v) for k, v in kwargs.items() if k != "disc_centres_m")):
        return []  # a type error, reported by the schema
    if not (isinstance(kwargs.get("disc_centres_m"), list)
            and _is_num(*kwargs["disc_centres_m"])):
        return []
    kwargs["disc_centres_m"] = tuple(float(c) for c in kwargs["disc_centres_m"])
    g = WheelsetGeometry(nominal_radius_m=float(r0),
                         taping_line_half_distance_m=float(fb) / 2 + 0.070, **kwargs)
    out = []
    for name, expected in g.problems():
        key = _WHEELSET_FROM_GEOMETRY.get(name, f"wheelset.{name}")
        value = geometry[key.split(".")[1]] if name in _WHEELSET_FROM_GEOMETRY else values[name]
        shown = repr(value) if isinstance(value, list) else _num(value)
        out.append(f"{key}: value {shown}; {expected}")
    return out


def _semantic_errors(cfg: Mapping) -> list[str]:
    """Cross-field rules that JSON Schema cannot express."""
    errors: list[str] = _range_errors(cfg) + _cant_errors(cfg) + _wheelset_errors(cfg)
    sims = cfg.get("simulations")
    ids: list[str] = []
    if isinstance(sims, list):
        ids = [s.get("id") for s in sims if isinstance(s, Mapping)]
        seen: set[str] = set()
        for i, sid in enumerate(ids):
            if sid in seen:
                errors.append(f"simulations[{i}].id: value {sid!r}; expected a unique id")
            seen.add(sid)
    run = cfg.get("run")
    if isinstance(run, list) and isinstance(sims, list):
        for i, sid in enumerate(run):
            if isinstance(sid, str) and sid not in ids:
                errors.append(
                    f"run[{i}]: value {sid!r}; expected a simulation id defined under "
                    f"simulations ({', '.join(map(str, ids))})"
                )
    geo = cfg.get("geometry")
    if isinstance(geo, Mapping):
        lo, hi = geo.get("lateral_shift_min_m"), geo.get("lateral_shift_max_m")
        step = geo.get("lateral_shift_step_m")
        if all(isinstance(v, (int, float)) for v in (lo, hi, step)) and hi - lo < step:
            errors.append(
                f"geometry.lateral_shift_max_m: value {hi!r}; expected at least one step "
                f"({step!r}) above geometry.lateral_shift_min_m ({lo!r})"
            )
        gauge, fb = geo.get("gauge_m"), geo.get("flange_back_distance_m")
        if isinstance(gauge, (int, float)) and isinstance(fb, (int, float)) and fb >= gauge:
            errors.append(
                f"geometry.flange_back_distance_m: value {fb!r}; expected less than "
                f"geometry.gauge_m ({gauge!r})"
            )
    return errors


def validate(cfg: Mapping, source: str = "configuration") -> dict:
    """Fill defaults and validate ``cfg``; return the complete config or raise ConfigError.

    Every error is collected, each message names the key path, the value and what is expected.
    """
    import jsonschema

    if not isinstance(cfg, Mapping):
        raise ConfigError([f"(top level): value {cfg!r}; expected a mapping of keys"], source)
    full = with_defaults(cfg)
    if "run" not in full and isinstance(full.get("simulations"), list):
        full["run"] = [s.get("id") for s in full["simulations"] if isinstance(s, Mapping)]
    messages = _expand_squeal_map(full)
    validator = jsonschema.Draft202012Validator(schema())
    messages += [
        _format_error(e)
        for e in sorted(validator.iter_errors(full), key=lambda e: list(map(str, e.path)))
    ]
    well_typed = not messages
    messages += _semantic_errors(full)
    if well_typed:
        # the resource guard (railsqueal.resources) needs every key present with its type
        from railsqueal import resources

        messages += resources.check(full)
    if messages:
        raise ConfigError(messages, source)
    return full


def squeal_map_id(base: str, radius: float, friction: float, speed: float | None,
                  damping: float) -> str:
    """Simulation id of a squeal-map point, e.g. III-r120mu0.4 (speed and damping only when
    swept: ...v60, ...z0.002)."""
    out = f"{base}-r{radius:g}mu{friction:g}"
    if speed is not None:
        out += f"v{speed:g}"
    if damping:
        out += f"z{damping:.6f}".rstrip("0")
    return out


def _expand_squeal_map(full: dict) -> list[str]:
    """Append the points of ``squeal_map`` to ``simulations`` (idempotent: points already
    there are kept). Returns error messages (a base that is not a simulation)."""
    m = full.get("squeal_map")
    sims = full.get("simulations")
    if not isinstance(m, Mapping) or not isinstance(sims, list):
        return []
    base_id = m.get("base")
    base = next((s for s in sims if isinstance(s, Mapping) and s.get("id") == base_id), None)
    if base is None:
        ids = [s.get("id") for s in sims if isinstance(s, Mapping)]
        return [f"squeal_map.base: value {base_id!r}; expected one of the simulation ids "
                f"{', '.join(map(str, ids))} (or squeal_map: null for no map; config.yaml's "
                "default map is based on III)"]
    try:
        speeds = m.get("speed_kmh") or [None]
        points = [(float(r), float(mu), v, float(z)) for r in m["radius_m"]
                  for mu in m["friction"] for v in speeds
                  for z in (m.get("added_wheel_axial_damping") or [0.0])]
    except (TypeError, ValueError, KeyError):
        return []  # the schema reports the malformed lists
    have = {s.get("id") for s in sims if isinstance(s, Mapping)}
    for r, mu, v, z in points:
        sid = squeal_map_id(str(base_id), r, mu, None if v is None else float(v), z)
        if sid in have:
            continue
        entry = {k: val for k, val in base.items() if k not in ("id", "map_point")}
        entry.update(id=sid, radius_m=r, friction=mu, added_wheel_axial_damping=z,
                     map_point=True)
        if v is not None:
            entry["speed_kmh"] = float(v)
        sims.append(entry)
        have.add(sid)
    return []


def squeal_map_ids(cfg: Mapping) -> list[str]:
    """Ids of the squeal-map points of a validated config."""
    return [s["id"] for s in cfg.get("simulations", []) if s.get("map_point")]


def read_yaml(path: str | Path) -> dict:
    """Read one YAML file; a missing or malformed file is a ConfigError naming it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError([f"cannot read {path}: {exc.strerror}"], str(path)) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError([f"not valid YAML: {exc}"], str(path)) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError([f"(top level): value {data!r}; expected a mapping of keys"], str(path))
    return data


def load(*paths: str | Path, overrides: Mapping | None = None) -> dict:
    """Load YAML file(s), deep-merged in order, then ``overrides``; validate and return.

    The merge is Snakemake's (:func:`deep_merge`): ``railsqueal config --configfile
    config/config.yaml --configfile overlay.yaml`` gives the configuration, and so the verdict,
    of ``snakemake --configfile overlay.yaml`` (the Snakefile's ``configfile:`` is
    config/config.yaml) — and ``--config-json`` that of ``--config``.
    """
    return validate(merge_files(*paths, overrides=overrides),
                    source=" + ".join(str(p) for p in paths))


def merge_files(*paths: str | Path, overrides: Mapping | None = None) -> dict:
    """The YAML files deep-merged in order, then ``overrides``, before validation."""
    if not paths:
        raise ConfigError(["no configuration file given"])
    merged: dict = {}
    for path in paths:
        merged = deep_merge(merged, read_yaml(path))
    if overrides:
        merged = deep_merge(merged, overrides)
    return merged


# --------------------------------------------------------------------------- access and digests


def simulation(cfg: Mapping, sim_id: str) -> dict:
    """The entry of simulation ``sim_id``; unknown ids raise a ConfigError listing the known."""
    for entry in cfg["simulations"]:
        if entry["id"] == sim_id:
            return dict(entry)
    known = ", ".join(s["id"] for s in cfg["simulations"])
    raise ConfigError([f"simulation id: value {sim_id!r}; expected one of {known}"])


def canonical_json(obj: Any) -> str:
    """Canonical JSON (sorted keys, no whitespace) used for every digest."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def stage_subset(cfg: Mapping, stage: str, sim_id: str | None = None) -> dict:
    """The part of the config that determines the artifact of ``stage``."""
    if stage not in STAGE_SECTIONS:
        raise ValueError(f"stage: value {stage!r}; expected one of {', '.join(STAGE_SECTIONS)}")
    subset: dict = {}
    for entry in STAGE_SECTIONS[stage]:
        section, _, key = entry.partition(".")
        if key:
            subset.setdefault(section, {})[key] = cfg[section][key]
        else:
            subset[section] = cfg[section]
    if sim_id is not None:
        subset["simulation"] = simulation(cfg, sim_id)
    return subset


def validate_stage_subset(subset: Mapping, stage: str) -> dict:
    """Validate a stage's config subset (what a Snakemake rule passes to its stage).

    Each section is checked against its part of the one schema, defaults filled; the
    ``simulation`` entry (simulation stages) against the schema of a simulation.
    """
    import jsonschema

    if stage not in STAGE_SECTIONS:
        raise ValueError(f"stage: value {stage!r}; expected one of {', '.join(STAGE_SECTIONS)}")
    if not isinstance(subset, Mapping):
        raise ConfigError([f"(top level): value {subset!r}; expected a mapping of sections"])
    root = schema()
    properties = dict(root["properties"])
    properties["simulation"] = root["properties"]["simulations"]["items"]
    sections = list(dict.fromkeys(entry.partition(".")[0] for entry in STAGE_SECTIONS[stage]))
    allowed = [*sections, "simulation"]
    sub_schema = {
        "type": "object",
        "additionalProperties": False,
        "required": sections,
        "properties": {key: properties[key] for key in allowed},
        "$defs": root["$defs"],
    }
    full = copy.deepcopy(dict(subset))
    _fill_defaults(full, sub_schema, sub_schema)
    if "simulation" not in subset:
        full.pop("simulation", None)
    validator = jsonschema.Draft202012Validator(sub_schema)
    messages = [_format_error(e) for e in validator.iter_errors(full)]
    # cross-field rules on what was given, not on defaults filled in for keys left out
    messages += _semantic_errors(subset)
    if messages:
        raise ConfigError(list(dict.fromkeys(messages)), f"configuration of stage {stage}")
    return full


def digest(cfg: Mapping, stage: str, sim_id: str | None = None) -> str:
    """sha256 of the canonical JSON of the stage's config subset."""
    return subset_digest(stage_subset(cfg, stage, sim_id))


def subset_digest(subset: Mapping) -> str:
    """sha256 of the canonical JSON of an already extracted config subset."""
    return hashlib.sha256(canonical_json(subset).encode()).hexdigest()
