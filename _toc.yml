format: jb-book
root: book/intro
parts:
  - caption: The paper, derived
    numbered: true
    chapters:
      - file: book/problem
      - file: book/lemma1
      - file: book/stretching
      - file: book/backstepping
  - caption: The paper, recomputed
    numbered: true
    chapters:
      - file: book/example1
      - file: book/example2
      - file: book/comparisons
  - caption: Beyond the paper
    numbered: true
    chapters:
      - file: book/parameters
      - file: book/sweep_T
      - file: book/sweep_gains
      - file: book/sweep_remark10
      - file: book/whatifs
      - file: book/claims
  - caption: About this book
    chapters:
      - file: book/reproducing
      - file: book/bibliography
