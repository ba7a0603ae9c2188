"""Token authentication for the test cluster, set before Ray is first imported (Ray reads its
authentication mode when it loads): the token in the environment, which the cluster, the driver
and every subprocess share, as the README's "Training on a cluster" sets it up."""

import os
import secrets

os.environ["RAY_AUTH_MODE"] = "token"
os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
