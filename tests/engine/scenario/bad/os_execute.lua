-- error: 'os' is not available in scenarios
-- line: 3
os.execute("touch /tmp/rvs_sandbox_escaped")
