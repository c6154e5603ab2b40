"""HDF5 artifacts of the pipeline stages (DESIGN.md §2).

Every stage writes one HDF5 file through :func:`write_artifact`:

* root attributes ``schema`` (``railsqueal.<kind>/<version>``), ``railsqueal_version``,
  ``created_utc``, ``config_digest``, ``input_digests`` (JSON: input name -> content digest),
  ``content_digest`` (sha256 over every dataset and its attributes) and provenance
  (``git_commit``, ``git_dirty``, library versions, ``command_line``, ``threads``);
* every dataset has a ``units`` (SI; ``"1"`` for dimensionless) and a ``description``;
* the file is written to a uniquely named temporary beside the target, flushed, fsynced and
  renamed onto the target with :func:`os.replace`, so a crash never leaves a file that looks
  complete; stale temporaries of the same target are swept;
* readers (:func:`read_artifact`) check the schema and the content digest and raise
  :class:`ArtifactError` naming the file, what was expected and what was found.

"Equal artifacts" (:func:`compare_artifacts`) means equal datasets and attributes except
``created_utc``.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import railsqueal

#: Attributes that legitimately differ between two runs of the same stage.
VOLATILE_ATTRS = frozenset({"created_utc", "run_cost"})
#: Root attributes excluded from the content digest (they describe the run, not the data).
_RUN_ATTRS = frozenset(
    {
        "created_utc",
        "content_digest",
        "git_commit",
        "git_dirty",
        "command_line",
        "threads",
        "versions",
        "railsqueal_version",
        "run_cost",
    }
)
STALE_TEMPORARY_SECONDS = 6 * 3600.0


class ArtifactError(RuntimeError):
    """An artifact is missing, truncated, corrupted or of another schema."""


@dataclass(frozen=True)
class Dataset:
    """One dataset to write: the array, its SI units and a one-line description."""

    data: Any
    units: str
    description: str

    def __post_init__(self):
        if not isinstance(self.units, str) or not self.units:
            raise ValueError(f"units: value {self.units!r}; expected a non-empty string")
        if not isinstance(self.description, str) or not self.description.strip():
            raise ValueError(
                f"description: value {self.description!r}; expected a one-line description"
            )


@dataclass
class Artifact:
    """An artifact read back: ``datasets`` (name -> array), their ``units``, root ``attrs``."""

    path: Path
    schema: str
    attrs: dict[str, Any]
    datasets: dict[str, np.ndarray] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    descriptions: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.datasets[name]
        except KeyError:
            raise KeyError(
                f"{self.path}: no dataset {name!r}; it has {', '.join(sorted(self.datasets))}"
            ) from None


# --------------------------------------------------------------------------- provenance


def _git_state() -> tuple[str, bool]:
    root = Path(railsqueal.__file__).resolve().parents[2]
    try:
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout
        return commit, bool(status.strip())
    except (OSError, subprocess.SubprocessError):
        return "unknown", False


def _versions() -> dict[str, str]:
    out = {"python": sys.version.split()[0]}
    for name in ("numpy", "scipy", "numba", "h5py"):
        try:
            module = __import__(name)
            out[name] = str(module.__version__)
        except ImportError:
            out[name] = "absent"
    return out


def provenance(command_line: list[str] | None = None) -> dict[str, Any]:
    """Provenance attributes of the current process."""
    commit, dirty = _git_state()
    threads = os.environ.get("NUMBA_NUM_THREADS") or os.environ.get("OMP_NUM_THREADS") or ""
    return {
        "railsqueal_version": railsqueal.__version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "versions": json.dumps(_versions(), sort_keys=True),
        "command_line": json.dumps(list(sys.argv if command_line is None else command_line)),
        "threads": threads,
    }


# --------------------------------------------------------------------------- digests


def _attr_bytes(value: Any) -> bytes:
    if isinstance(value, bytes):
        return value
    if isinstance(value, np.ndarray):
        return value.dtype.str.encode() + repr(value.shape).encode() + value.tobytes()
    if isinstance(value, (np.generic,)):
        return repr(value.item()).encode()
    return repr(value).encode()


def _dataset_digest_update(h, name: str, data: np.ndarray, attrs: Mapping[str, Any]) -> None:
    h.update(name.encode() + b"\0")
    if data.dtype.kind in "OUS":
        flat = [x.decode() if isinstance(x, bytes) else str(x) for x in data.ravel().tolist()]
        h.update(json.dumps([list(data.shape), flat]).encode())
    else:
        arr = np.ascontiguousarray(data)
        h.update(arr.dtype.str.encode() + repr(arr.shape).encode() + arr.tobytes())
    for key in sorted(attrs):
        h.update(key.encode() + b"=" + _attr_bytes(attrs[key]) + b"\0")


def _content_digest(entries: list[tuple[str, np.ndarray, dict]], root_attrs: Mapping) -> str:
    h = hashlib.sha256()
    for key in sorted(root_attrs):
        if key not in _RUN_ATTRS:
            h.update(key.encode() + b"=" + _attr_bytes(root_attrs[key]) + b"\0")
    for name, data, attrs in sorted(entries, key=lambda e: e[0]):
        _dataset_digest_update(h, name, data, attrs)
    return h.hexdigest()


def content_digest(path: str | Path) -> str:
    """The stored content digest of an artifact (what downstream files record as input)."""
    with _open(Path(path)) as f:
        value = f.attrs.get("content_digest")
        if value is None:
            raise ArtifactError(f"{path}: no content_digest attribute; not a railsqueal artifact")
        return str(value)


# --------------------------------------------------------------------------- writing


def dataset_array(datasets: Mapping[str, Any], name: str) -> np.ndarray:
    """Array of ``name`` in a stage's ``{name: array or (array, units, description)}`` mapping
    (the form a stage kernel returns and :func:`read_artifact` gives back as plain arrays)."""
    v = datasets[name]
    return np.asarray(v[0] if isinstance(v, tuple) else v)


def _as_array(value: Any) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind == "O":
        bad = [x for x in arr.ravel().tolist() if not isinstance(x, (str, bytes))]
        if bad:
            raise TypeError(f"dataset value {bad[0]!r}: expected numbers, booleans or strings")
    if arr.dtype.kind in "UO":
        return np.asarray([str(x) for x in arr.ravel().tolist()], dtype=object).reshape(arr.shape)
    if arr.dtype.kind == "b":
        return arr.astype(np.int8)
    return arr


def sweep_stale_temporaries(target: Path, max_age_s: float = STALE_TEMPORARY_SECONDS) -> int:
    """Remove leftover temporaries of ``target`` (dead writer on this host, or too old)."""
    removed = 0
    host = socket.gethostname()
    now = time.time()
    for tmp in target.parent.glob(f".{target.name}.*.tmp"):
        parts = tmp.name[len(target.name) + 2 : -4].split(".")
        stale = False
        try:
            age = now - tmp.stat().st_mtime
        except OSError:
            continue
        if age > max_age_s:
            stale = True
        elif len(parts) >= 3 and parts[0] == host and parts[1].isdigit():
            pid = int(parts[1])
            if pid != os.getpid():
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    stale = True
                except PermissionError:
                    pass
        if stale:
            try:
                tmp.unlink()
                removed += 1
            except OSError:
                pass
    return removed


def write_artifact(
    path: str | Path,
    schema: str,
    datasets: Mapping[str, Dataset],
    *,
    config_digest: str,
    inputs: Mapping[str, str | Path] | None = None,
    attrs: Mapping[str, Any] | None = None,
    command_line: list[str] | None = None,
) -> Path:
    """Write an artifact atomically; return its path.

    ``datasets`` names may contain ``/`` (HDF5 groups). ``inputs`` maps an input name to the
    path of an input artifact, whose content digest is recorded. ``attrs`` are extra root
    attributes (scalars or strings).
    """
    import h5py

    path = Path(path)
    if path.is_dir():
        raise ArtifactError(f"{path}: is a folder; expected the path of the artifact file")
    if "/" not in schema or not schema.startswith("railsqueal."):
        raise ValueError(f"schema: value {schema!r}; expected 'railsqueal.<kind>/<version>'")
    if not datasets:
        raise ValueError(f"datasets for {path}: empty; expected at least one dataset")
    path.parent.mkdir(parents=True, exist_ok=True)
    sweep_stale_temporaries(path)

    input_digests = {name: content_digest(p) for name, p in sorted((inputs or {}).items())}
    root_attrs: dict[str, Any] = {
        "schema": schema,
        "config_digest": config_digest,
        "input_digests": json.dumps(input_digests, sort_keys=True),
    }
    root_attrs.update(provenance(command_line))
    for key, value in (attrs or {}).items():
        if key in root_attrs:
            raise ValueError(f"attrs: key {key!r} is reserved for the artifact header")
        root_attrs[key] = value
    root_attrs["created_utc"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")

    entries: list[tuple[str, np.ndarray, dict]] = []
    for name, ds in datasets.items():
        if not isinstance(ds, Dataset):
            raise TypeError(f"dataset {name!r}: expected railsqueal.io.Dataset, got {type(ds)}")
        entries.append(
            (name, _as_array(ds.data), {"units": ds.units, "description": ds.description})
        )
    root_attrs["content_digest"] = _content_digest(entries, root_attrs)

    tmp = path.parent / f".{path.name}.{socket.gethostname()}.{os.getpid()}.{uuid.uuid4().hex}.tmp"
    try:
        with h5py.File(tmp, "w", track_order=True) as f:
            for key, value in root_attrs.items():
                f.attrs[key] = value
            for name, data, ds_attrs in entries:
                if data.dtype == object:
                    dset = f.create_dataset(name, data=data, dtype=h5py.string_dtype("utf-8"))
                else:
                    dset = f.create_dataset(name, data=data)
                for key, value in ds_attrs.items():
                    dset.attrs[key] = value
            f.flush()
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        try:
            dir_fd = os.open(path.parent, os.O_RDONLY)
            try:
                os.fsync(dir_fd)
            finally:
                os.close(dir_fd)
        except OSError:
            pass
    except BaseException:
        try:
            tmp.unlink()
        except OSError:
            pass
        raise
    return path


# --------------------------------------------------------------------------- reading


_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def is_hdf5(path: str | Path) -> bool:
    """True if the file starts with the HDF5 signature (at byte 0 or after a user block of
    512, 1024, 2048, ... bytes), whether or not the rest of it is intact."""
    path = Path(path)
    try:
        size = path.stat().st_size
        with open(path, "rb") as f:
            offset = 0
            while offset + 8 <= size:
                f.seek(offset)
                if f.read(8) == _HDF5_SIGNATURE:
                    return True
                offset = 512 if offset == 0 else 2 * offset
    except OSError:
        return False
    return False


def _open(path: Path):
    import h5py

    if not path.exists():
        raise ArtifactError(f"{path}: no such artifact (has its stage run?)")
    if path.is_dir():
        raise ArtifactError(f"{path}: a folder, not an artifact (expected an HDF5 file)")
    if not is_hdf5(path):
        raise ArtifactError(f"{path}: not an artifact (not an HDF5 file)")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise ArtifactError(
            f"{path}: cannot be read as HDF5 ({exc}); the file is truncated or corrupted — "
            "delete it and rerun its stage"
        ) from None


def _decode(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def read_artifact(path: str | Path, schema: str | None = None, *, verify: bool = True) -> Artifact:
    """Read an artifact; check its schema (if given) and its content digest."""
    import h5py

    path = Path(path)
    entries: list[tuple[str, np.ndarray, dict]] = []
    try:
        with _open(path) as f:
            attrs = {k: _decode(v) for k, v in f.attrs.items()}
            found = attrs.get("schema")
            if found is None:
                raise ArtifactError(f"{path}: no schema attribute; not a railsqueal artifact")
            if schema is not None and found != schema:
                raise ArtifactError(
                    f"{path}: schema mismatch: expected {schema!r}, found {found!r}"
                )

            def visit(name, obj):
                if isinstance(obj, h5py.Dataset):
                    if obj.dtype.kind == "O" or h5py.check_string_dtype(obj.dtype) is not None:
                        data = np.asarray(obj.asstr()[()], dtype=object)
                    else:
                        data = obj[()]
                    ds_attrs = {k: _decode(v) for k, v in obj.attrs.items()}
                    entries.append((name, np.asarray(data), ds_attrs))

            f.visititems(visit)
    except ArtifactError:
        raise
    except (OSError, KeyError, RuntimeError) as exc:
        raise ArtifactError(f"{path}: truncated or corrupted ({exc}); rerun its stage") from None

    if verify:
        stored = attrs.get("content_digest")
        actual = _content_digest(entries, attrs)
        if stored != actual:
            raise ArtifactError(
                f"{path}: content digest mismatch (stored {str(stored)[:12]}…, "
                f"computed {actual[:12]}…); the file was modified or is corrupted"
            )
    art = Artifact(path=path, schema=str(found), attrs=attrs)
    for name, data, ds_attrs in entries:
        art.datasets[name] = data
        art.units[name] = str(ds_attrs.get("units", ""))
        art.descriptions[name] = str(ds_attrs.get("description", ""))
    return art


def compare_artifacts(a: str | Path, b: str | Path, ignore=VOLATILE_ATTRS) -> list[str]:
    """Differences between two artifacts (datasets and attributes, except ``ignore``)."""
    x, y = read_artifact(a), read_artifact(b)
    diffs: list[str] = []
    for key in sorted(set(x.attrs) | set(y.attrs)):
        if key in ignore:
            continue
        if x.attrs.get(key) != y.attrs.get(key):
            diffs.append(f"attribute {key}: {x.attrs.get(key)!r} != {y.attrs.get(key)!r}")
    for name in sorted(set(x.datasets) | set(y.datasets)):
        if name not in x.datasets or name not in y.datasets:
            diffs.append(f"dataset {name}: present in only one file")
            continue
        u, v = x.datasets[name], y.datasets[name]
        same = u.shape == v.shape and (
            np.array_equal(u, v, equal_nan=True) if u.dtype.kind in "fc" else np.array_equal(u, v)
        )
        if not same:
            diffs.append(f"dataset {name}: values differ")
        if x.units[name] != y.units[name] or x.descriptions[name] != y.descriptions[name]:
            diffs.append(f"dataset {name}: attributes differ")
    return diffs


def describe(path: str | Path) -> str:
    """Human-readable summary of an artifact: what it is and where it came from."""
    return describe_checked(path)[0]


def describe_checked(path: str | Path) -> tuple[str, bool]:
    """:func:`describe`'s text and whether the artifact passed its integrity check (content
    digest). A file that cannot be read as an artifact at all raises ArtifactError."""
    art = read_artifact(path, verify=False)
    try:
        read_artifact(path, verify=True)
        integrity, ok = "content digest verified", True
    except ArtifactError as exc:
        integrity, ok = f"INTEGRITY PROBLEM: {exc}", False
    lines = [f"{art.path}", f"  schema          {art.schema}", f"  integrity       {integrity}"]
    header = (
        "railsqueal_version",
        "created_utc",
        "config_digest",
        "content_digest",
        "git_commit",
        "git_dirty",
        "threads",
        "command_line",
        "versions",
        "input_digests",
    )
    keys = [k for k in header if k in art.attrs]
    keys += sorted(set(art.attrs) - set(header) - {"schema"})
    for key in keys:
        lines.append(f"  {key:<15} {art.attrs[key]}")
    lines.append(f"  datasets ({len(art.datasets)}):")
    for name in sorted(art.datasets):
        data = art.datasets[name]
        shape = "x".join(map(str, data.shape)) or "scalar"
        lines.append(
            f"    {name:<40} {shape:>12} {str(data.dtype):>8} [{art.units[name]}]  "
            f"{art.descriptions[name]}"
        )
    return "\n".join(lines), ok
