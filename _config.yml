# Jupyter Book 1 (Sphinx) configuration of the pptc book. Build: jupyter-book build . -W
title: "PPTC of state-constrained high-order nonlinear systems: a reproducible companion"
author: the pptc-book developers
copyright: "2026"
logo: ""
only_build_toc_files: true
# exclude_patterns replaces Jupyter Book's defaults, so _build stays in it; hidden folders
# (.venv, .pytest_cache with its README.md, .ci) and the repository's own Markdown are excluded
exclude_patterns: [_build, "**/_build", ".*", "**/.*", README.md, "**/README.md", "**/node_modules",
                   "**.ipynb_checkpoints", out, tests, tools, benchmarks, pptc, book/_vendor, _sweeps]

execute:
  # forced: the cache does not notice changes to the imported library and would serve stale numbers
  execute_notebooks: force
  timeout: 900
  allow_errors: false
  run_in_temp: false

parse:
  myst_enable_extensions: [amsmath, dollarmath, colon_fence, deflist, substitution, html_image]

bibtex_bibfiles:
  - book/references.bib

html:
  favicon: book/_static_src/favicon.svg
  use_download_button: true
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  local_extensions:
    pptc_book: book/_ext
    pptc_a11y: book/_ext
  extra_extensions: [sphinx_proof]
  config:
    # everything is served from the build: nothing on a CDN is reachable offline
    html_static_path: [book/_vendor]
    mathjax_path: mathjax/tex-mml-chtml.js
    nb_ipywidgets_js:
      widgets/embed.js: {}
    html_context:
      default_mode: light
    html_show_copyright: true
    # citations by the number in the paper's reference list ([20], [47]; [Paper] for the paper):
    # the paper's text names no authors or years (book/references.bib), so author_year cannot work
    bibtex_default_style: pptc
    bibtex_reference_style: label
    nb_execution_show_tb: true
    nb_merge_streams: true
    nb_render_markdown_format: myst
    numfig: true
    # the book's own figures and tables are numbered per chapter (Figure 6.2, Table 3.1), so that they
    # cannot be mistaken for the paper's Figs. 1-12, which every caption names ("Fig. 3, recomputed")
    # (the paper's lemmas, assumptions and definition carry the paper's numbers instead: book/_ext)
    numfig_secnum_depth: 1
    numfig_format: {figure: "Figure %s", table: "Table %s", code-block: "Listing %s", section: "Section %s"}
    math_numfig: true
    math_eqref_format: "({number})"
    suppress_warnings: ["mystnb.unknown_mime_type"]
