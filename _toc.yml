format: jb-book
root: book/index
chapters:
  - file: book/introduction
  - file: book/kl_bow
  - file: book/hickman
  - file: book/marlow
  - file: book/detailed_model
  - file: book/flexible_string
  - file: book/six_joint_chain
  - file: book/simple_model
  - file: book/kooi_vs_simple
  - file: book/experiment
  - file: book/design_studies
  - file: book/virtualbow
  - file: book/diagnosis
  - file: book/explorer
  - file: book/atlas
  - file: book/bibliography
