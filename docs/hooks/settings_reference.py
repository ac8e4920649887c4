"""MkDocs hook: the servo settings reference, ``reference/settings.md``, generated from
``how_policy.settings`` (every setting, its group, each servo's default, the values it allows and its
meaning)."""

from __future__ import annotations

GENERATED_PAGE = "reference/settings.md"


def settings_reference_markdown() -> str:
    """The page: an introduction and :func:`how_policy.settings.settings_table`."""
    from how_policy.settings import MeetingSettings, settings_table

    return ("# Servo settings reference\n\n"
            "Generated from the settings dataclasses of `how_policy/settings.py`; where each setting was "
            "chosen, and the measurement behind it, is on [the settings page](../settings.md).\n\n"
            "## The feature servos\n\n" + settings_table()
            + "\n## The hand-meeting servo\n\n" + settings_table((MeetingSettings,)))


def on_files(files, config):
    """Add the generated page (before the nav is built, so the nav may list it)."""
    from mkdocs.structure.files import File

    files.append(File.generated(config, GENERATED_PAGE, content=settings_reference_markdown()))
    return files


if __name__ == "__main__":
    print(settings_reference_markdown(), end="")
