#!/bin/sh
# An agent that never reads its stdin: it names itself, then sleeps.
echo '{"name":"deaf"}'
sleep 600
