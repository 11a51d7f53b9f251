name: bad-restart
components:
  pong:
    executable: /bin/true
    restart:
      policy: sometimes
      backoff_s: 0.1
