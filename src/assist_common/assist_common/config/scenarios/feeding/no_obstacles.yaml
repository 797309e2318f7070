# §1.3.5: hands far from the path (task defaults).
