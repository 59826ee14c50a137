# 8 workers train in bfloat16, as checked on FetchPush's 8-worker schedule (conf/preset_task/her_paper_precision).
precision: bfloat16
