name: bad-stop-timeout
components:
  pong:
    executable: /bin/true
    stop_timeout_s: 0
