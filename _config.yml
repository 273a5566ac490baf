title: bowlib — Bow and Arrow Efficiency, rebuilt
author: the bowlib developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, README.md, tests, bowlib, tools, .ci, "**.ipynb_checkpoints"]

execute:
  execute_notebooks: cache
  timeout: 600
  allow_errors: false
  stderr_output: error

# Citations: book/references.bib, listed in the chapter book/bibliography.md
bibtex_bibfiles: [book/references.bib]

sphinx:
  # MathJax 3 is served from the built book (_static/mathjax/, copied there from the pip package
  # sphinx-mathjax-offline): no formula needs a network connection.
  extra_extensions: [sphinx.ext.mathjax, sphinx-mathjax-offline]
  # the bibliography labelled [Author year], as the chapters cite (book/_ext/bowlib_bibstyle.py)
  local_extensions:
    bowlib_bibstyle: book/_ext
  config:
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    nb_merge_streams: true
    nb_render_markdown_format: myst
    mathjax_path: mathjax/tex-chtml.js
    # no ipywidgets JavaScript from a CDN: the explorer's static page shows figures, not widgets
    nb_ipywidgets_js: {}
    bibtex_default_style: bowlib-authoryear
    bibtex_reference_style: bowlib-authoryear
    # book/_static/book.css: outputs that fit their column (wrapping text, compact tables)
    html_static_path: [book/_static]
    html_css_files: [book.css]

parse:
  myst_enable_extensions: [dollarmath, amsmath]

html:
  use_repository_button: false
  home_page_in_navbar: true
