"""What an agent is made of, by name: the presets (the paper's ``paper-sim`` and ``paper-ev3``, and
``nav``, ``nav-ev3``) and the settings table that ``--set KEY=VALUE`` and sweep specs share.

- :mod:`~wisardq.config.presets`: ``AgentConfig`` and the named presets;
- :mod:`~wisardq.config.settings`: one ``Param`` line per key, parsing, checking and applying them.
"""
