# A required component that fails at once, every time: after its retries the graph must stop.
name: required-dies
components:
  bystander:
    executable: /bin/sleep
    args: ["300"]
  crasher:
    executable: /bin/sh
    args: [-c, "exit 3"]
    depends_on: [bystander]
    restart: {policy: on-failure, backoff_s: 0.1, backoff_max_s: 0.4, max_retries: 2}
    required: true
