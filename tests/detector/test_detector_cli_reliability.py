"""detect-waterline under hostile inputs (issue 13): outputs, limits, streaming, names."""

from __future__ import annotations

import gc
import os
import stat
import struct
import weakref
import zlib

import cv2
import pytest

import detector.cli as cli
from detector.cli import main
from detector.synthetic import make_scene


def write_rgb(path, rgb):
    assert cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return str(path)


@pytest.fixture(scope="module")
def scene():
    return make_scene(48, 96, slope=0.05, noise_sigma=4, seed=1)


@pytest.fixture
def frame(tmp_path, scene):
    return write_rgb(tmp_path / "frame.png", scene.image)


def run_cli(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def one_error(rc, err, match):
    assert rc == 2, err
    assert err.count("\n") == 1 and err.startswith("detect-waterline: error: "), err
    assert match in err, err


def png_header_only(path, width, height):
    """A PNG signature + IHDR chunk claiming ``width x height`` (no pixel data)."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk)
    return str(path)


def test_json_refuses_fifo_symlink_and_the_input_image(tmp_path, capsys, frame):
    """Item 1: only regular files are replaced; the thing at PATH is left as it was."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    link = tmp_path / "link.json"
    target = tmp_path / "target.txt"
    target.write_text("keep me")
    link.symlink_to(target)
    before = (tmp_path / "frame.png").read_bytes()
    for path, match in [
        (fifo, "not a regular file"),
        (link, "symbolic link"),
        (frame, "is the input image"),
        (tmp_path, "not a regular file"),
    ]:
        rc, _, err = run_cli(capsys, frame, "--json", path)
        one_error(rc, err, match)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert link.is_symlink() and target.read_text() == "keep me"
    assert (tmp_path / "frame.png").read_bytes() == before


@pytest.mark.skipif(os.geteuid() != 0, reason="mknod of a character device needs root")
def test_json_refuses_a_character_device(tmp_path, capsys, frame):
    """Item 1, the reported case: a char device (like /dev/null) stays a device."""
    fake = tmp_path / "fake"
    os.mknod(fake, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    rc, _, err = run_cli(capsys, frame, "--json", fake)
    one_error(rc, err, "not a regular file")
    assert stat.S_ISCHR(os.lstat(fake).st_mode)


def test_outputs_honour_the_umask(tmp_path, capsys, frame):
    """Item 13: JSON and overlays get 0666 minus the umask, not mkstemp's 0600."""
    old = os.umask(0o022)
    try:
        rc, _, err = run_cli(
            capsys, frame, "--json", tmp_path / "o.json", "--overlay", tmp_path / "ov"
        )
    finally:
        os.umask(old)
    assert rc == 0, err
    assert stat.S_IMODE(os.stat(tmp_path / "o.json").st_mode) == 0o644
    (overlay,) = (tmp_path / "ov").iterdir()
    assert stat.S_IMODE(os.stat(overlay).st_mode) == 0o644


def test_pixel_limits_before_decoding(tmp_path, capsys, frame):
    """Items 5 and 8: a PNG header claiming 2^31 px or 5000x5000 is refused in one line."""
    huge = png_header_only(tmp_path / "huge.png", 65536, 32768)
    big = png_header_only(tmp_path / "big.png", 5000, 5000)
    for path in (huge, big):
        rc, out, err = run_cli(capsys, frame, path, "--method", "line-robust")
        one_error(rc, err, "the limit is 4194304")
        assert out == ""  # nothing ran on the good first image


def test_directory_is_named_a_directory(tmp_path, capsys, frame):
    """Item 15: a directory is not reported as 'no such file'."""
    rc, _, err = run_cli(capsys, frame, tmp_path)
    one_error(rc, err, "is a directory")


def test_param_error_names_the_parameter(capsys, frame):
    """Item 5: --param eps1=abc names eps1 instead of a Python comparison error."""
    rc, _, err = run_cli(capsys, frame, "--param", "eps1=abc")
    one_error(rc, err, "--param eps1: expected a number, got 'abc'")


def test_overlay_names_never_collide(tmp_path, capsys, scene):
    """Item 15: d1/a.png, d2/a.png and a-1.png give three overlays."""
    (tmp_path / "d1").mkdir()
    (tmp_path / "d2").mkdir()
    paths = [
        write_rgb(tmp_path / "d1" / "a.png", scene.image),
        write_rgb(tmp_path / "d2" / "a.png", scene.image[:, ::-1].copy()),
        write_rgb(tmp_path / "a-1.png", scene.image),
    ]
    rc, _, err = run_cli(capsys, *paths, "--method", "line-global", "--overlay", tmp_path / "ov")
    assert rc == 0, err
    assert len(list((tmp_path / "ov").iterdir())) == 3


def test_images_are_streamed(tmp_path, capsys, scene, monkeypatch):
    """Item 15: at most one decoded image is alive at a time (not all of them at once)."""
    paths = [write_rgb(tmp_path / f"f{i}.png", scene.image) for i in range(4)]
    alive: list[weakref.ref] = []
    most = []
    real = cli.read_rgb

    def counting(path):
        gc.collect()
        most.append(sum(r() is not None for r in alive))
        image = real(path)
        alive.append(weakref.ref(image))
        return image

    monkeypatch.setattr(cli, "read_rgb", counting)
    rc, _, err = run_cli(capsys, *paths, "--method", "line-global", "--json", tmp_path / "o.json")
    assert rc == 0, err
    assert len(most) >= 4 and max(most) <= 1


def test_overlay_file_that_is_a_symlink_is_refused(tmp_path, capsys, frame):
    ov = tmp_path / "ov"
    ov.mkdir()
    target = tmp_path / "keep.txt"
    target.write_text("keep")
    (ov / "frame.wei2018.png").symlink_to(target)
    rc, _, err = run_cli(capsys, frame, "--overlay", ov)
    one_error(rc, err, "symbolic link")
    assert target.read_text() == "keep"
