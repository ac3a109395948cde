# The cross-check spread over GitLab's parallel jobs, then one report: copy to .gitlab-ci.yml.
# `parallel: N` gives each job CI_NODE_INDEX (1..N) and CI_NODE_TOTAL, which are --shard's K and N. Each shard job
# writes a complete report and succeeds once it is written; the merge job joins them and its exit code is the
# verdict (0 passed, 1 a verdict failed, 2 not judged). The JUnit report's image attachments are paths relative to
# $CI_PROJECT_DIR (reports/junit.py), as GitLab's test report reads them from the job's artifacts.
# tests/test_ci_example.py runs the two jobs' scripts locally (N = 2, one stage).
stages: [crosscheck, report]

variables:
  PY: .venv/bin/python
  # Which scenes (empty: the whole library), e.g. "--stage lines --stage triangles".
  CROSSCHECK_SELECTION: ""

default:
  image: debian:12
  before_script:
    - bash scripts/setup.sh

crosscheck-shard:
  stage: crosscheck
  parallel: 3
  script:
    - $PY -m crosscheck run $CROSSCHECK_SELECTION --shard "$CI_NODE_INDEX/$CI_NODE_TOTAL" --out "reports/shard-$CI_NODE_INDEX" || test -f "reports/shard-$CI_NODE_INDEX/results.json"
  artifacts:
    when: always
    paths:
      - reports/shard-*/

crosscheck-merge:
  stage: report
  needs: [crosscheck-shard]
  when: always
  script:
    - $PY -m crosscheck merge reports/shard-* --out reports/out --junit reports/out/junit.xml
  artifacts:
    when: always
    paths:
      - reports/out/
    reports:
      junit: reports/out/junit.xml
