# pre-commit hooks for repositories that keep GMoDS models (README, "pre-commit").
- id: gmodsctl-check
  name: gmodsctl check
  description: Lint .gmods and agentTool III .goal models (compiler-grade diagnostics).
  entry: gmodsctl check --strict
  language: python
  files: \.(gmods|goal)$
- id: gmodsctl-fmt
  name: gmodsctl fmt
  description: Lay out .gmods and .trace files canonically (comments and order kept).
  entry: gmodsctl fmt
  language: python
  files: \.(gmods|trace)$
- id: gmodsctl-verify
  name: gmodsctl verify
  description: Prove Constraints 5.1-5.5 and the models' properties (slower; run on push).
  entry: gmodsctl verify
  language: python
  files: \.gmods$
  stages: [pre-push, manual]
