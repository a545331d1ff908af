"""The in-process lab: closed-loop experiments on the real cores, without middleware.

ROS-free, beside the process side of :mod:`boomstab_bringup` (launcher, supervisor, recorder,
replay, the ``boomstab`` command line): these modules run plant -> estimator -> controller in
one process and turn the runs into the paper's tables. The lab may read bags through
``boomstab_bringup.recording``; ``boomstab_bringup`` never imports the lab.

- :mod:`.closed_loop`: one run (``run_closed_loop``);
- :mod:`.objective`: Table 6 reductions against no control, the targets, the search's cost;
- :mod:`.experiments`: one candidate setting run and scored, the authority experiments;
- :mod:`.search`: the grid and compass search, and the parameter file it writes;
- :mod:`.compare`: the controllers side by side, Tables 5-6, report and figures;
- :mod:`.poles`: Table 5 with the controller (the discrete closed loop linearised);
- :mod:`.faultloop`: closed loops with injected faults, the fault table;
- :mod:`.estimator_study`: the estimator against the plant's truth;
- :mod:`.noise_floor`, :mod:`.rest_envelope`: the supervision's thresholds from healthy runs;
- :mod:`.sweep`, :mod:`.sweep_ranges`, :mod:`.sweep_report`: runs over random machine variants;
- :mod:`.report`, :mod:`.plots`: the demo's report and a single run's figures;
- :mod:`.commands`: the ``boomstab`` subcommands of the lab.
"""
