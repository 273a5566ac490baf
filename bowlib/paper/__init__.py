"""The reproduction of the paper "Bow and Arrow Efficiency" and the book's other chapters.

One module per chapter or topic; each function returns plain numbers, or a table of them (a pandas
DataFrame with units in the headers), that the chapter shows and ``tests/`` asserts, with the
published values beside ours, labelled with whose they are (Baugh 2011, Kooi 1983, Marlow 1981):

* :mod:`~bowlib.paper.designs` — the paper's bows (trapezoidal limbs, circular-arc tiller) and woods;
* :mod:`~bowlib.paper.kl_bow` — "The KL bow": statics beside Kooi's numbers;
* :mod:`~bowlib.paper.hickman` — "Hickman's model": parameters, statics, closed-form checks;
* :mod:`~bowlib.paper.marlow` — "Marlow's model": Marlow's example reproduced on the KL bow;
* :mod:`~bowlib.paper.six_joint_chain` — "The six-joint chain": springs, masses, convergence;
* :mod:`~bowlib.paper.simple_model` — "The simple model": matching, statics, shot, fit window;
* :mod:`~bowlib.paper.detailed_model` — "The detailed model": the Kooi row, convergence, checks;
* :mod:`~bowlib.paper.kooi_vs_simple` — "Kooi vs the simple model": the paper's row as a table;
* :mod:`~bowlib.paper.experiment` — "Comparison with experiment": friction fitted to 164/150 ft/s;
* :mod:`~bowlib.paper.design_studies` — "Design studies" (a)–(d);
* :mod:`~bowlib.paper.summary` — the landing page's table of every published number;
* :mod:`~bowlib.paper.tables` — helpers for the chapters' tables;
* :mod:`~bowlib.paper.explorer` — the explorer's widgets.

The model itself is :mod:`bowlib`; the independent check solvers are in :mod:`bowlib.check`.
"""
