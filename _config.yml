# Jupyter Book 1.x configuration for the qcar book.
title: "qcar: reduced-order quarter-car models"
author: the qcar developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [.venv, .git, .pytest_cache, .ci, _build, README.md, tests, qcar, tools, benchmarks, "**.ipynb_checkpoints"]

execute:
  # Every build executes every chapter; tests check the stored outputs (nbval).
  execute_notebooks: force
  timeout: 600
  allow_errors: false

parse:
  myst_enable_extensions: [amsmath, colon_fence, dollarmath, deflist]

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: false
  home_page_in_navbar: true
  extra_footer: "Numbers in this book come from executed code; the paper's values are quoted only for comparison."

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx_exercise
  config:
    # MathJax is served from _static/mathjax (sphinx-mathjax-offline): no network needed.
    mathjax_path: mathjax/tex-chtml.js
    bibtex_reference_style: author_year
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    html_show_sourcelink: false
