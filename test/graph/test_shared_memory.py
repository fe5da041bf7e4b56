"""Fast DDS's shared memory that a killed process left is removed; what a live one holds stays."""

import fcntl
import os

from suspension_regen.graph.shared_memory import remove_stale_shared_memory


def segment(directory, name):
    for path in (name, f"{name}_el", f"sem.{name}_mutex"):
        (directory / path).write_bytes(b"")


def test_a_segment_whose_lock_nobody_holds_goes_with_its_lock_and_mutex(tmp_path):
    segment(tmp_path, "fastrtps_dead")
    removed = remove_stale_shared_memory(tmp_path)
    assert sorted(removed) == ["fastrtps_dead", "fastrtps_dead_el", "sem.fastrtps_dead_mutex"]
    assert list(tmp_path.iterdir()) == []


def test_a_segment_a_live_process_holds_stays(tmp_path):
    segment(tmp_path, "fastrtps_live")
    held = os.open(tmp_path / "fastrtps_live_el", os.O_RDWR)
    try:
        fcntl.flock(held, fcntl.LOCK_EX)
        child = os.fork()
        if child == 0:  # another process, as the launcher is to a node's segment
            os._exit(len(remove_stale_shared_memory(tmp_path)))
        _, status = os.waitpid(child, 0)
        assert os.waitstatus_to_exitcode(status) == 0
    finally:
        os.close(held)
    assert (tmp_path / "fastrtps_live").exists()


def test_a_port_without_a_lock_file_goes_and_other_files_stay(tmp_path):
    (tmp_path / "fastrtps_port7413").write_bytes(b"")
    (tmp_path / "sem.fastrtps_port7413_mutex").write_bytes(b"")
    (tmp_path / "someone_else").write_bytes(b"")
    removed = remove_stale_shared_memory(tmp_path)
    assert sorted(removed) == ["fastrtps_port7413", "sem.fastrtps_port7413_mutex"]
    assert [p.name for p in tmp_path.iterdir()] == ["someone_else"]


def test_no_directory_removes_nothing(tmp_path):
    assert remove_stale_shared_memory(tmp_path / "absent") == []
