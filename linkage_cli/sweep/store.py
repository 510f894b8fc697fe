"""The folder of a sweep (``--out DIR``): what it is, the chunks done, the tables.

    DIR/sweep.json         the sweep: file (and a digest of its text), parameters,
                           variants, chunk size, budget; a rerun must match it
    DIR/chunks/NNNNNN.parquet
                           the rows of one finished chunk (written whole, then renamed:
                           a chunk file is never half written)
    DIR/results.parquet    every row, in variant order (written at the end)
    DIR/results.csv        the same as CSV
    DIR/selected.csv       the rows ``--where`` selects, best first

A rerun with the same sweep skips the chunks whose files exist: a sweep stopped
(Ctrl-C, a lost machine) goes on where it stopped.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..mechanism.errors import UsageError
from . import rows as sweep_rows

MANIFEST = "sweep.json"
CHUNKS = "chunks"


def digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


class Store:
    """The folder ``out`` of the sweep described by ``manifest`` (a dict, JSON-ready)."""

    def __init__(self, out: str | Path, manifest: dict):
        self.out = Path(out)
        self.manifest = manifest
        self.paths: list[str] = [p["path"] for p in manifest["parameters"]]
        self.joints: list[str] = manifest["joints"]

    def open(self) -> None:
        """Create the folder, or check that it holds this very sweep (a usage error if
        it holds another)."""
        if self.out.exists() and not self.out.is_dir():
            raise UsageError(f"--out {self.out}: not a folder")
        self.out.mkdir(parents=True, exist_ok=True)
        (self.out / CHUNKS).mkdir(exist_ok=True)
        path = self.out / MANIFEST
        if path.exists():
            try:
                earlier = json.loads(path.read_text())
            except (OSError, ValueError):
                earlier = None
            if earlier != self.manifest:
                raise UsageError(
                    f"--out {self.out}: the folder holds another sweep ({path} differs: other "
                    "file contents, parameters, variants, chunk size or budget); choose "
                    "another folder, or remove this one to start again")
            return
        path.write_text(json.dumps(self.manifest, indent=2) + "\n")

    def chunk_path(self, chunk: int) -> Path:
        return self.out / CHUNKS / f"{chunk:06d}.parquet"

    def done(self) -> set[int]:
        """The chunks whose rows are on disk."""
        found = set()
        for p in (self.out / CHUNKS).glob("*.parquet"):
            if p.stem.isdigit():
                found.add(int(p.stem))
        return found

    def write_chunk(self, chunk: int, rows: list[dict]) -> None:
        import pyarrow.parquet as pq

        table = self.table(rows)
        path = self.chunk_path(chunk)
        partial = path.with_suffix(".partial")
        pq.write_table(table, partial)
        os.replace(partial, path)

    def table(self, rows: list[dict]):
        """Rows as a pyarrow table of the sweep's schema."""
        import pyarrow as pa

        schema = sweep_rows.arrow_schema(self.paths, self.joints)
        full = [sweep_rows.blank(r, self.paths, self.joints) for r in rows]
        return pa.Table.from_pylist(full, schema=schema)

    def results(self):
        """Every finished chunk's rows, in variant order (a pyarrow table)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = sweep_rows.arrow_schema(self.paths, self.joints)
        parts = [pq.read_table(self.chunk_path(c), schema=schema) for c in sorted(self.done())]
        table = pa.concat_tables(parts) if parts else schema.empty_table()
        return table.sort_by("variant")

    def write_results(self, table) -> tuple[Path, Path]:
        import pyarrow.csv as pcsv
        import pyarrow.parquet as pq

        parquet, csv = self.out / "results.parquet", self.out / "results.csv"
        pq.write_table(table, parquet)
        pcsv.write_csv(table, csv)
        return parquet, csv


def read_results(out: str | Path):
    """The manifest and the results table of a finished sweep folder (for plots)."""
    import pyarrow.parquet as pq

    out = Path(out)
    try:
        manifest = json.loads((out / MANIFEST).read_text())
        table = pq.read_table(out / "results.parquet")
    except (OSError, ValueError) as exc:
        raise UsageError(f"{out}: not a finished sweep folder ({exc})") from None
    return manifest, table
