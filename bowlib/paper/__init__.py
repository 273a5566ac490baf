"""The reproduction of the paper "Bow and Arrow Efficiency" and the book's other chapters.

One module per chapter or topic; each function returns plain numbers that the chapter shows and
``tests/`` asserts, with the paper's own values beside ours, labelled as the paper's; the
``*_table``/``*_tables`` functions turn them into the chapters' tables (pandas DataFrames with
units in the headers):

* :mod:`~bowlib.paper.designs` — the paper's bows (trapezoidal limbs, circular-arc tiller) and woods;
* :mod:`~bowlib.paper.kl_bow` — "The KL bow": statics beside Kooi's numbers;
* :mod:`~bowlib.paper.detailed_model` — "The detailed model": the Kooi row, convergence, checks;
* :mod:`~bowlib.paper.kooi_vs_simple` — "Kooi vs the simple model": the paper's row as a table;
* :mod:`~bowlib.paper.experiment` — "Comparison with experiment": friction fitted to 164/150 ft/s;
* :mod:`~bowlib.paper.design_studies` — "Design studies" (a)–(d);
* :mod:`~bowlib.paper.summary` — the landing page's table of every paper number;
* :mod:`~bowlib.paper.explorer` — the explorer's widgets.

The model itself is :mod:`bowlib`; the independent check solvers are in :mod:`bowlib.check`.
"""
