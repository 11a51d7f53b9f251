name: unknown-key
components:
  pong:
    executable: /bin/true
    restrat: {policy: always}
