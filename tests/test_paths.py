"""vsim.core.paths.read_toml: data files parsed once, every caller given its own copy."""

import os

from vsim.core.paths import read_toml


def test_read_toml_copies_and_follows_edits(tmp_path):
    f = tmp_path / "data.toml"
    f.write_text("[a]\nx = 1.0\nlist = [1, 2]\n")
    first = read_toml(f)
    first["a"]["x"] = 99.0  # a caller changing what it was given
    first["a"]["list"].append(3)
    assert read_toml(f) == {"a": {"x": 1.0, "list": [1, 2]}}
    # an edited file is read again, even one of the same size and (coarse) time
    st = f.stat()
    f.write_text("[a]\nx = 2.0\nlist = [1, 2]\n")
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns + 1))
    assert read_toml(f)["a"]["x"] == 2.0
