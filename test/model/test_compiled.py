"""The kernels' disk cache is stamped with every model source file, so no stale kernel loads."""

import os

from suspension_regen.model import chain, compiled, linkage_generator


def test_every_kernel_carries_the_whole_models_stamp():
    for function in (chain.run_steps, linkage_generator.linkage_generator_step):
        locator = vars(function)["_cache"]._impl.locator
        assert isinstance(locator, compiled._LOCATORS)
        assert locator.get_source_stamp() == compiled.MODEL_STAMP


def test_the_stamp_changes_when_any_model_file_changes(tmp_path, monkeypatch):
    for path in compiled.MODEL_DIRECTORY.glob("*.py"):
        (tmp_path / path.name).write_bytes(path.read_bytes())
    monkeypatch.setattr(compiled, "MODEL_DIRECTORY", tmp_path)
    before = compiled._model_stamp()
    generator = tmp_path / "generator.py"
    status = generator.stat()
    os.utime(generator, ns=(status.st_atime_ns, status.st_mtime_ns + 1_000_000))
    assert compiled._model_stamp() != before
