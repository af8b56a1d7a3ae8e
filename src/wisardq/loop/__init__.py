"""The loop of Figure 7 run over a simulated robot, many cycles at a time.

- :mod:`~wisardq.loop.session`: ``Session`` (a run of one or more robots, advanced in chunks),
  ``simulate`` and ``simulate_batch``;
- :mod:`~wisardq.loop.rollout`: the fused compiled loop, batches of robots in parallel threads;
- :mod:`~wisardq.loop.stepwise`: every other pairing, cycle by cycle through ``SelfLearningAgent``;
- :mod:`~wisardq.loop.tally`: what a run counts as it goes (metrics and figures without a trace);
- :mod:`~wisardq.loop.live`: the run behind the live pygame view;
- :mod:`~wisardq.loop.compile_ahead`, :mod:`~wisardq.loop.numba_start`,
  :mod:`~wisardq.loop.roomy_stack`: a cold start that compiles less and sooner.
"""
