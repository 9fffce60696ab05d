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


def test_write_quietly_leaves_no_tmp_when_the_write_fails(tmp_path, monkeypatch):
    """A cache write that fails mid-way (the disk full as the text is written) costs the
    next run a measurement, and leaves nothing behind: no ``*.tmp``, no cache file."""
    import io

    import pytest

    from vsim.core import paths

    class FullDisk(io.StringIO):
        def write(self, _text):
            raise OSError(28, "No space left on device")

    real_fdopen = os.fdopen

    def fdopen(fd, *args, **kwargs):
        os.close(fd)
        return FullDisk()

    target = tmp_path / "cache" / "trims.json"
    monkeypatch.setattr(paths.os, "fdopen", fdopen)
    paths.write_quietly(target, "{}")  # swallowed: a cache is optional
    assert list((tmp_path / "cache").iterdir()) == []

    class Interrupted(io.StringIO):
        def write(self, _text):
            raise KeyboardInterrupt

    monkeypatch.setattr(paths.os, "fdopen", lambda fd, *a, **k: (os.close(fd), Interrupted())[1])
    with pytest.raises(KeyboardInterrupt):  # not swallowed, but cleaned up
        paths.write_quietly(target, "{}")
    assert list((tmp_path / "cache").iterdir()) == []
    monkeypatch.setattr(paths.os, "fdopen", real_fdopen)
    paths.write_quietly(target, '{"ok": 1}')  # and a good write still lands whole
    assert [p.name for p in (tmp_path / "cache").iterdir()] == ["trims.json"]
    assert target.read_text() == '{"ok": 1}'
