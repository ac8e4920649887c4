"""MkDocs hook: the settings reference, ``reference/settings.md``, generated from ``how_policy.settings``
(every servo setting, its group, each servo's default, the values it allows and its meaning) and
``cloth_eval.settings`` (the sweep's dictionary builds and conditions) and ``cloth_eval.fit`` (the recipe
search's space)."""

from __future__ import annotations

GENERATED_PAGE = "reference/settings.md"


def settings_reference_markdown() -> str:
    """The page: an introduction, :func:`how_policy.settings.settings_table` and
    :func:`cloth_eval.settings.reference_table` of the dictionary builds and the conditions."""
    from how_policy.settings import MeetingSettings, settings_table

    from cloth_eval.fit import KMEANS_DIMS, search_space_table
    from cloth_eval.settings import BackendSettings, Condition, DictionarySettings, FitSettings, reference_table

    return ("# Settings reference\n\n"
            "Generated from the settings dataclasses of `how_policy/settings.py` (the servos) and "
            "`cloth_eval/settings.py` (the sweep's dictionary builds and conditions); where each servo setting "
            "was chosen, and the measurement behind it, is on [the settings page](../settings.md).\n\n"
            "## The feature servos\n\n" + settings_table()
            + "\n## The hand-meeting servo\n\n" + settings_table((MeetingSettings,))
            + "\n## Dictionary builds\n\nThe keys of a sweep config's `dictionary` section (and of a method's), "
              "the `build` ones also the flags of `scripts.build_dictionary` (`--n-words`, ...).\n\n"
            + reference_table(DictionarySettings)
            + "\n## Conditions\n\nThe keys of an entry of a sweep config's `conditions` (besides its `name`); "
              "`human_*` apply to the human-in-the-loop tasks only.\n\n" + reference_table(Condition)
            + "\n## The recipe search\n\nThe dimensions of `cloth_eval.fit.SEARCH_SPACE` ([Fit a servo](../fit.md)); "
              f"every trial's dictionary clusters on {KMEANS_DIMS} principal components (`kmeans_dims`), and a "
              "dimension of `where: env` is searched on the tasks whose env takes that keyword.\n\n"
            + search_space_table()
            + "\nThe search's own settings (`cloth_eval.settings.FitSettings`: `fit_recipe`'s keywords and "
              "`cloth-fit`'s flags):\n\n" + reference_table(FitSettings)
            + "\n## Where the work runs\n\n`cloth_eval.settings.BackendSettings`: the flags `--backend`, "
              "`--workers` and `--ray-address` of the sweep (`cloth-sweep`) and of the recipe search (`cloth-fit`; "
              "`fit_recipe(..., backend=BackendSettings(...))`).\n\n" + reference_table(BackendSettings))


def on_files(files, config):
    """Add the generated page (before the nav is built, so the nav may list it)."""
    from mkdocs.structure.files import File

    files.append(File.generated(config, GENERATED_PAGE, content=settings_reference_markdown()))
    return files


if __name__ == "__main__":
    print(settings_reference_markdown(), end="")
