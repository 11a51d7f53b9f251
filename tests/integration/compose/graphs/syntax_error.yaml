name: syntax-error
components:
  pong:
    executable: /bin/true
    args: [--role, pong
  ping:
    executable: /bin/true
