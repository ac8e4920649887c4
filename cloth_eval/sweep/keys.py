"""The sweep's row and cell formats; the content hashes (canonical-JSON digests, the package versions
in every config hash, the keys of cached demonstrations and dictionaries) are :mod:`cloth_eval.builds`'s."""

from __future__ import annotations

from cloth_eval.builds import (DICTIONARY_CACHE_FORMAT, VERSION_PACKAGES, dataset_key, dictionary_key, digest,
                               package_versions)

__all__ = ["CELL_FORMAT", "DICTIONARY_CACHE_FORMAT", "ROW_FORMAT", "ROW_FORMAT_1", "VERSION_PACKAGES", "dataset_key",
           "dictionary_key", "digest", "package_versions"]

ROW_FORMAT = "cloth_servo_suite.sweep_row/2"
"""The format of a row (:mod:`cloth_eval.sweep.rows`): ``label`` names the row's method entry, ``method``
its registry method."""
ROW_FORMAT_1 = "cloth_servo_suite.sweep_row/1"
"""The rows before format 2 (``method`` the label, ``registry_method`` the registry method); they still read."""
CELL_FORMAT = ROW_FORMAT_1
"""The format tag hashed into every config hash (what decides a cell's episodes), unchanged since rows of
format 1, so that their hashes stay valid."""
