# geri farm: submission and status against a stand-in sbatch (tests/farm/submit.sh), and the
# whole round trip on a real one-node Slurm cluster (tests/farm/slurm_cluster.sh, label farm).
set(FARM_DIR ${CMAKE_CURRENT_SOURCE_DIR}/farm)
add_test(NAME cli.farm.submit COMMAND bash ${FARM_DIR}/submit.sh $<TARGET_FILE:geri> ${FARM_DIR}/scene.json ${CLI_OUT}/farm-submit)
set_tests_properties(cli.farm.submit PROPERTIES LABELS cli)
add_test(NAME cli.farm.help COMMAND geri farm submit --help)
set_tests_properties(cli.farm.help PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "--chunk.*--cpus-per-task.*--dry-run")

# The Slurm test starts daemons and renders for a minute: only in the plain build (the
# sanitized build, tools/test-sanitized, does not register it). It exits 77 (skipped) only where
# Slurm cannot be installed or started, and says why.
if(NOT GERI_SANITIZE)
  add_test(NAME farm.slurm COMMAND bash ${FARM_DIR}/slurm_cluster.sh $<TARGET_FILE:geri> ${FARM_DIR}/scene.json)
  set_tests_properties(farm.slurm PROPERTIES LABELS farm SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
endif()
