namespace stepguard {}
