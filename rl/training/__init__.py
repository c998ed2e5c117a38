"""The training application over the product MDP: settings, runs, resume, evaluation.

* :mod:`ldlf.rl.training.config` -- :class:`~ldlf.rl.training.config.Args` and one config per
  trainer (the ``ldlf train`` command line is generated from them);
* :mod:`ldlf.rl.training.train` -- :func:`~ldlf.rl.training.train.train`: one run, its files;
* :mod:`ldlf.rl.training.resume` -- checkpoints and ``--resume``;
* :mod:`ldlf.rl.training.evaluate` -- acting with a trained run's policy;
* :mod:`ldlf.rl.training.runs` -- reading run folders back.

This layer sits above the agents and the product MDP and below the integrations and the
command line (``tests/test_layers.py``).
"""
