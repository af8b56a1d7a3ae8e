"""What a run leaves behind: its folder, its figures, its checkpoints and the docs' generated sections.

- :mod:`~wisardq.output.single_run`: one run into its run folder (``RunRequest``, ``run_to_folder``: ``wisardq run``);
- :mod:`~wisardq.output.runfolder`: run folders that appear whole or not at all;
- :mod:`~wisardq.output.metrics`: ``metrics.json`` from a tally or a trace;
- :mod:`~wisardq.output.figures`, :mod:`~wisardq.output.plots`: the paper's figures (Pillow) and
  the report panels (matplotlib);
- :mod:`~wisardq.output.checkpoint`: crash-safe checkpoints, validated before they are resumed;
- :mod:`~wisardq.output.trace_stream`: the per-cycle trace, streamed in chunks;
- :mod:`~wisardq.output.docsection`: the generated sections of Markdown files.
"""
