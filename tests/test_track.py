"""`vs-lines track`, the replay plant: the vision and a law on recorded frames, without a robot.

One cell run is recorded once (`vs-lines run --record`, truth known); its frames are then replayed as the
recording itself, as a folder of PNGs, as an MP4 and as a ROS 2 bag written here; and the sources' faults
(missing, empty, damaged, ambiguous) end in exit 2 or in a named frame status.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vs_lines.cli import main
from vs_lines.geometry.screw import camera_screw
from vs_lines.plants.replay import FRAME_STATUSES
from vs_lines.plants.replay_pose import sequence_noise
from vs_lines.plants.replay_sources import open_source
from vs_lines.record import paths
from vs_lines.record.reader import read_recording

#: The recorded run: the paper's complex motion (50 cm and 80°, near a singular view), far views included.
SCENARIO = "complex"


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A cell run of the translation scenario recorded with its taught frame and what teaching found."""
    folder = tmp_path_factory.mktemp("recorded")
    path = folder / "run.rrd"
    assert main(["run", "--scenario", SCENARIO, "--record", str(path), "--summary", str(folder / "run.json")]) == 0
    return path


@pytest.fixture(scope="module")
def frames(recording: Path) -> list:
    """The recording's frames (images and truth) and its taught frame."""
    source = open_source(recording)
    return [source.taught_image, *list(source.frames)]


def _track(*args: str) -> tuple[int, list[dict], dict]:
    results = Path(args[args.index("--results") + 1])
    summary = Path(args[args.index("--summary") + 1])
    status = main(["track", *args])
    lines = [json.loads(line) for line in results.read_text().splitlines()] if results.exists() else []
    return status, lines, json.loads(summary.read_text()) if summary.exists() else {}


def test_recording_replayed_within_its_bounds(recording: Path, tmp_path: Path) -> None:
    """The recording: every frame tracked, one results line per frame with the contract's keys, the estimated
    pose within its stated bound of the truth in ≥ 95 % of the frames (translation and rotation each), the
    last pose within its bound of the taught one."""
    status, lines, summary = _track(str(recording), "--results", str(tmp_path / "f.jsonl"), "--summary",
                                    str(tmp_path / "t.json"), "--record", str(tmp_path / "t.rrd"))
    assert status == 0
    assert summary["status"] == "tracked" and summary["frames"] == len(lines) > 100
    assert summary["camera"]["source"] == "the recording" and summary["laser"]["source"] == "the recording"
    assert [line["frame"] for line in lines] == list(range(len(lines)))
    for line in lines:
        assert line["status"] in FRAME_STATUSES
        assert set(line) >= {"frame", "status", "screw", "pose", "accuracy"}
    tracked = [line for line in lines if line["status"] == "tracked"]
    assert len(tracked) >= 0.95 * len(lines)
    assert all(len(line["screw"]) == 6 and len(line["pose"]["translation_m"]) == 3 for line in tracked)
    truth = summary["truth"]
    assert truth["frames"] >= 0.9 * len(lines)
    assert truth["translation_within_bound"] >= 0.95 and truth["rotation_within_bound"] >= 0.95
    last = summary["last"]
    assert np.linalg.norm(last["pose"]["translation_m"]) <= last["accuracy"]["translation_m"]
    # the screws the law computes from the recorded frames are the closed loop's within the noise: the
    # difference of two measurements of noise σ_replay and σ_loop (each the sequence's own, sequence_noise) has
    # a standard deviation of at most σ = √(σ_replay² + σ_loop²) when nothing else separates them, so, whatever
    # the noise's distribution (Chebyshev), at most 1/2 of the frames differ by √2 σ or more and at most 1/9 by
    # 3 σ or more, per component
    recorded = read_recording(recording)
    omega, v = recorded.series[paths.ROTATION_CONTROL], recorded.series[paths.TRANSLATION_CONTROL]
    replayed = np.array([line["screw"] for line in tracked])
    run = np.array([camera_screw(v[line["time_s"]], omega[line["time_s"]]) for line in tracked])
    consecutive = np.ones(len(replayed), bool)
    sigma = np.sqrt(sequence_noise(replayed, consecutive)[0] + sequence_noise(run, consecutive)[0])
    z = np.abs(replayed - run) / sigma
    assert np.all(np.median(z, axis=0) < np.sqrt(2.0)) and np.all((z >= 3.0).mean(axis=0) <= 1.0 / 9.0)
    assert (tmp_path / "t.rrd").stat().st_size > 10_000


def test_folder_of_pngs_with_the_scenarios_laser(frames: list, tmp_path: Path) -> None:
    """A folder of PNGs (the taught frame first, a damaged file and a black frame among them): the laser's
    image line and k come from the scenario's [laser]; the damaged file is unreadable_frame, the black frame
    lost_features, and the frames after them are tracked again (re-detection)."""
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    images = [frame if isinstance(frame, np.ndarray) else frame.image for frame in frames[:60]]
    for i, image in enumerate(images):
        cv2.imwrite(str(folder / f"{i:04d}.png"), image[..., ::-1])
    (folder / "0030.png").write_bytes(b"not a png")
    cv2.imwrite(str(folder / "0031.png"), np.zeros_like(images[0]))
    status, lines, summary = _track(str(folder), "--scenario", SCENARIO, "--results", str(tmp_path / "f.jsonl"),
                                    "--summary", str(tmp_path / "t.json"))
    assert status == 0
    assert summary["laser"]["source"] == "[laser]" and summary["laser"]["k_px_per_m"] != 0
    assert len(lines) == 60
    assert lines[30]["status"] == "unreadable_frame" and "cannot be decoded" in lines[30]["message"]
    assert lines[31]["status"] == "lost_features"
    assert all(line["status"] == "tracked" for line in lines[32:])
    assert summary["by_status"]["unreadable_frame"] == 1 and summary["by_status"]["lost_features"] == 1


def test_mp4(frames: list, tmp_path: Path) -> None:
    """A video file (written with PyAV) is read frame by frame."""
    import av

    path = tmp_path / "run.mp4"
    images = [frames[0]] + [frame.image for frame in frames[1:41]]
    with av.open(str(path), "w") as container:
        stream = container.add_stream("mpeg4", rate=25)
        stream.width, stream.height, stream.pix_fmt = images[0].shape[1], images[0].shape[0], "yuv420p"
        stream.bit_rate = 8_000_000
        for image in images:
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    status, lines, summary = _track(str(path), "--scenario", SCENARIO, "--results", str(tmp_path / "f.jsonl"),
                                    "--summary", str(tmp_path / "t.json"))
    assert status == 0 and summary["kind"] == "video"
    assert len(lines) == len(images) and summary["tracked"] >= 0.9 * len(images)


def _write_bag(path: Path, images: list[np.ndarray], topics: tuple[str, ...] = ("/camera/image_raw",)) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    Image, Header, Time = (store.types[name] for name in ("sensor_msgs/msg/Image", "std_msgs/msg/Header",
                                                          "builtin_interfaces/msg/Time"))
    with Writer(path, version=8) as writer:
        for topic in topics:
            connection = writer.add_connection(topic, Image.__msgtype__, typestore=store)
            for i, image in enumerate(images):
                stamp = 1_000_000_000 + 20_000_000 * i
                message = Image(header=Header(stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id="cam"),
                                height=image.shape[0], width=image.shape[1], encoding="bgr8", is_bigendian=0,
                                step=3 * image.shape[1], data=np.ascontiguousarray(image[..., ::-1]).reshape(-1))
                writer.write(connection, stamp, store.serialize_cdr(message, Image.__msgtype__))


def test_ros2_bag(frames: list, tmp_path: Path) -> None:
    """A rosbag2 written here (bgr8 sensor_msgs/Image): its one image topic is read, with the bag's times."""
    images = [frames[0]] + [frame.image for frame in frames[1:31]]
    _write_bag(tmp_path / "bag", images)
    status, lines, summary = _track(str(tmp_path / "bag"), "--scenario", SCENARIO, "--results",
                                    str(tmp_path / "f.jsonl"), "--summary", str(tmp_path / "t.json"))
    assert status == 0 and summary["kind"] == "bag" and summary["tracked"] == len(images)
    assert lines[1]["time_s"] == pytest.approx(1.02)


def test_bag_with_two_image_topics_needs_topic(frames: list, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Two image topics: exit 2 naming them, and --topic picks one."""
    _write_bag(tmp_path / "bag", [frames[0]] * 3, ("/left/image", "/right/image"))
    assert main(["track", str(tmp_path / "bag"), "--results", str(tmp_path / "f.jsonl")]) == 2
    assert "/left/image, /right/image" in capsys.readouterr().err
    status, _, summary = _track(str(tmp_path / "bag"), "--topic", "/left/image", "--scenario", SCENARIO,
                                "--results", str(tmp_path / "f.jsonl"), "--summary", str(tmp_path / "t.json"))
    assert status == 0 and summary["frames"] == 3


@pytest.mark.parametrize("make, expected", [
    (lambda p: p / "missing", "no such file or folder"),
    (lambda p: (p / "empty").mkdir() or p / "empty", "no image files"),
    (lambda p: (p / "notes.txt").write_text("x") and p / "notes.txt", "not a source the replay reads"),
    (lambda p: (p / "bad.rrd").write_bytes(b"garbage") and p / "bad.rrd", "not a rerun recording"),
])
def test_bad_sources_exit_2(make, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    source = make(tmp_path)
    assert main(["track", str(source), "--results", str(tmp_path / "f.jsonl")]) == 2
    assert expected in capsys.readouterr().err


def test_taught_image_without_the_trihedron_exits_2(frames: list, tmp_path: Path,
                                                    capsys: pytest.CaptureFixture) -> None:
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    cv2.imwrite(str(folder / "0.png"), frames[0][..., ::-1])
    cv2.imwrite(str(tmp_path / "black.png"), np.zeros_like(frames[0]))
    assert main(["track", str(folder), "--taught", str(tmp_path / "black.png"), "--results",
                 str(tmp_path / "f.jsonl")]) == 2
    assert "the taught image" in capsys.readouterr().err


def test_no_frame_tracked_exits_1(frames: list, tmp_path: Path) -> None:
    """Frames that never show the trihedron: every frame lost_features, exit 1, the summary says so."""
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    for i in range(3):
        cv2.imwrite(str(folder / f"{i}.png"), np.zeros_like(frames[0]))
    cv2.imwrite(str(tmp_path / "taught.png"), frames[0][..., ::-1])
    status, lines, summary = _track(str(folder), "--taught", str(tmp_path / "taught.png"), "--scenario", SCENARIO,
                                    "--results", str(tmp_path / "f.jsonl"), "--summary", str(tmp_path / "t.json"))
    assert status == 1 and summary["status"] == "lost_features" and summary["tracked"] == 0
    assert [line["status"] for line in lines] == ["lost_features"] * 3


def test_without_laser_the_depth_is_free(frames: list, tmp_path: Path) -> None:
    """[laser] enabled = false: the translation and its bound are None (free), never guessed; the rotation is
    still estimated and bounded."""
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    for i, frame in enumerate(frames[:40]):
        cv2.imwrite(str(folder / f"{i:03d}.png"), (frame if isinstance(frame, np.ndarray) else frame.image)[..., ::-1])
    scenario = tmp_path / "nolaser.toml"
    builtin = Path(__file__).resolve().parents[1] / "scenes" / f"{SCENARIO}.toml"
    scenario.write_text(builtin.read_text().replace('name = "complex"', 'name = "nolaser"')
                        + "\n[laser]\nenabled = false\n")
    status, lines, summary = _track(str(folder), "--scenario", str(scenario), "--results", str(tmp_path / "f.jsonl"),
                                    "--summary", str(tmp_path / "t.json"))
    assert status == 0 and summary["laser"] is None
    last = lines[-1]
    assert last["pose"]["translation_m"] is None and last["accuracy"]["translation_m"] is None
    assert last["accuracy"]["free"] and last["accuracy"]["rotation_deg"] is not None


def test_sequence_noise_recovers_white_noise_on_a_smooth_motion() -> None:
    """The noise of frames along a smooth (quadratic) motion plus white noise of σ = 0.01 is measured as σ
    (within its sampling error over 2000 frames), whatever the motion."""
    rng = np.random.default_rng(3)
    t = np.arange(2000, dtype=float)
    motion = np.stack([1e-3 * t, 2e-6 * t**2, np.sin(t / 400.0)], axis=1)
    variance, count = sequence_noise(motion + 0.01 * rng.standard_normal(motion.shape), np.ones(2000, bool))
    assert count > 1900
    assert np.sqrt(variance) == pytest.approx([0.01] * 3, rel=0.1)
    gaps = np.ones(2000, bool)
    gaps[::10] = False  # a loss every 10 frames: no window of 17 consecutive frames
    assert np.isnan(sequence_noise(motion, gaps)[0]).all()


def test_outputs_checked_before_anything_runs(recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--results on the source itself, or on a folder: exit 2 before anything is read."""
    assert main(["track", str(recording), "--results", str(recording)]) == 2
    assert main(["track", str(recording), "--results", str(tmp_path)]) == 2
    shutil.rmtree(tmp_path, ignore_errors=True)


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_replay_keeps_the_frames_done(frames: list, tmp_path: Path, signum: int, code: int) -> None:
    """Ctrl-C or SIGTERM while replaying: exit 130 / 143, the summary says interrupted, and every frame done
    before the signal is in the results file, whole and in order."""
    import cv2

    folder = tmp_path / "frames"
    folder.mkdir()
    images = [frames[0]] + [frame.image for frame in frames[1:]]
    for i in range(400):
        cv2.imwrite(str(folder / f"{i:04d}.png"), images[i % len(images)][..., ::-1])
    results, summary = tmp_path / "f.jsonl", tmp_path / "t.json"
    process = subprocess.Popen([sys.executable, "-m", "vs_lines", "track", str(folder), "--scenario", SCENARIO,
                                "--results", str(results), "--summary", str(summary)], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (results.exists() and results.stat().st_size > 0):
            time.sleep(0.2)
        process.send_signal(signum)
        _, stderr = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == code and "Traceback" not in stderr
    done = json.loads(summary.read_text())
    assert done["status"] == "interrupted" and 0 < done["frames"] < 400
    lines = [json.loads(line) for line in results.read_text().splitlines()]
    assert [line["frame"] for line in lines] == list(range(done["frames"]))


def test_vsl_track_is_vs_lines_track(recording: Path, tmp_path: Path) -> None:
    """The flat API's track (`import vs_lines as vsl`) gives `vs-lines track`'s summary and results lines, its
    status a vsl.Status."""
    import vs_lines as vsl

    result = vsl.track(vsl.load(SCENARIO), recording, results=tmp_path / "api.jsonl")
    status, lines, summary = _track(str(recording), "--results", str(tmp_path / "cli.jsonl"), "--summary",
                                    str(tmp_path / "cli.json"))
    assert status == 0 and result.status is vsl.Status.TRACKED
    mine = result.to_dict()
    assert set(mine) == set(summary)
    for key in set(mine) - {"timing_ms"}:
        assert json.dumps(mine[key], sort_keys=True) == json.dumps(summary[key], sort_keys=True), key
    assert [json.loads(x)["pose"] for x in (tmp_path / "api.jsonl").read_text().splitlines()] == \
        [line["pose"] for line in lines]
