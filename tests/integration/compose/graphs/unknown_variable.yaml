name: unknown-variable
vars: {transport: shm}
components:
  pong:
    executable: /bin/true
    args: [--transport, "${transprot}"]
