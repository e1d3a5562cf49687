"""The data folders ship with the package."""

from lipscript.resources import grammar_dir, visemes_dir


def test_data_folders_resolve():
    assert grammar_dir().is_dir()
    assert visemes_dir().is_dir()
