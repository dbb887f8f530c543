# An example token file (security.tokens_file; docs/SECURITY.md, "API tokens and roles").
# Only the SHA-256 of each token is kept here: make a token and its digest with
#   t=$(openssl rand -hex 32); echo "$t"; printf %s "$t" | sha256sum
# The digests below are of the placeholder tokens "example-gateway-token-change-me",
# "example-auditor-token-change-me" and "example-admin-token-change-me": replace them.
tokens:
  - name: gateway-site-a            # a wearable gateway: predicts for its sessions, reads its own decision records
    role: gateway
    sha256: 23b21e275a8422263bbf2348d41d0153886b913424063e530104dc822e375ae7
    sessions: ["site-a-*"]
    namespaces: ["site-a"]
  - name: safety-review             # read-only review of every decision record (docs/DECISIONS.md); may not predict
    role: auditor
    sha256: b629b93bb4168a1e55979e585bb1254e77acbb92d55f83fde98153ebaf3f9c1c
    namespaces: ["site-a"]
  - name: ops                       # the operator: everything
    role: admin
    sha256: 2ceb1727a7e1eee0a9652a733c3f19997d47b65b2ce7bdaec8dbc8ad2b1202cb
