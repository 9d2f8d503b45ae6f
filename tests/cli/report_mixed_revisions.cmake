# A report folder whose results come from two revisions, one of them uncommitted, and that
# misses registered cases: `sphfdem report` must exit 1 and say all three in summary.json.
#   -DSPHFDEM=<binary> -DWORK=<scratch folder>
file(REMOVE_RECURSE ${WORK})
foreach(pair "hugoniot_eos;aaaaaaaaaaaa" "fdem_patch;bbbbbbbbbbbb-dirty")
  list(GET pair 0 name)
  list(GET pair 1 rev)
  file(WRITE ${WORK}/${name}/result.json
       "{\"case\": \"${name}\", \"description\": \"d\", \"status\": \"pass\", \"threads\": 1, \"wall_s\": 1.0,
        \"steps\": 1, \"particles\": 1, \"state_hash\": \"00\", \"program\": {\"git_revision\": \"${rev}\"},
        \"metrics\": [], \"plots\": [], \"regression\": [], \"notes\": []}")
endforeach()
execute_process(COMMAND ${SPHFDEM} report --reports ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "sphfdem report exited ${rc}, expected 1\n${out}${err}")
endif()
file(READ ${WORK}/summary.json summary)
string(JSON status GET "${summary}" status)
if(NOT status STREQUAL "incomplete")
  message(FATAL_ERROR "summary status is ${status}, expected incomplete")
endif()
string(JSON problems GET "${summary}" problems)
foreach(text "2 revisions" "bbbbbbbbbbbb-dirty is not a committed revision" "without a result here" "moriguchi_flume")
  string(FIND "${problems}" "${text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "summary.json problems do not say \"${text}\": ${problems}")
  endif()
endforeach()
file(READ ${WORK}/report.md md)
string(FIND "${md}" "INCOMPLETE" at)
if(at EQUAL -1)
  message(FATAL_ERROR "report.md does not say INCOMPLETE")
endif()
message(STATUS "ok: ${err}")
